// Closed-loop batch speed: ClosedLoop steps per second on one core with the feedback delay and
// the measurement filter active (tau = 0.1 s, T_f = 0.05 s, Table 1, V = -1 m/s, paper gains),
// with and without the run metrics around it.
#include <benchmark/benchmark.h>

#include "delay_stability/tool_process.h"
#include "trailer_control/closed_loop.h"
#include "trailer_control/run_metrics.h"

namespace {

using namespace trailer_control;

ClosedLoopConfig config() {
  LoopParamMaps m = loopParamMaps(
      delay_stability::findPackageFile("trailer_dynamics", "config/car_trailer_full.yaml"), "");
  m.plant.numbers["V"] = -1.0;
  m.plant.numbers["initial/psi2"] = 0.05;
  m.plant.numbers["duration"] = 40.0;
  m.controller.numbers["P_Y"] = -0.6566;
  m.controller.numbers["P_psi1"] = 6.182;
  m.controller.numbers["P_psi2"] = 10.0;
  m.controller.numbers["tau"] = 0.1;
  m.controller.numbers["T_f"] = 0.05;
  return closedLoopConfig(m);
}

void BM_ClosedLoopBatchSteps(benchmark::State& st) {
  ClosedLoop loop(config());
  long steps = 0;
  for (auto _ : st) {
    loop.reset();
    while (!loop.finished()) loop.advance();
    steps += loop.index();
    benchmark::DoNotOptimize(loop.state()[0]);
  }
  st.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopBatchSteps)->Unit(benchmark::kMillisecond);

void BM_ClosedLoopBatchMetrics(benchmark::State& st) {
  ClosedLoop loop(config());
  EarlyStopOptions off;
  off.enabled = false;
  long steps = 0;
  for (auto _ : st) {
    const RunMetrics m = runMetrics(loop, off, -0.5);
    steps += m.steps;
    benchmark::DoNotOptimize(m.decay_rate);
  }
  st.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopBatchMetrics)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
