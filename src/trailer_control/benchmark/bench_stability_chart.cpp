// 400 x 400 stability charts of the full-scale car-trailer on 2 threads (Google Benchmark):
// no delay, tau = 0.1 s, and tau = 0.1 s with the measurement filter.
#include <benchmark/benchmark.h>

#include <ctime>

#include "trailer_control/trailer_stability.h"

using namespace trailer_control;

namespace {

void chart(benchmark::State& st, double tau, double T_f, int n) {
  const TrailerStability m(trailer_model::CarTrailerParams::table1(), -1.0);
  LoopOptions o;
  o.tau = tau;
  o.T_f = T_f;
  ChartOptions co;
  co.threads = 2;
  long stable = 0;
  timespec c0, c1;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  for (auto _ : st) {
    const auto pts = stabilityChart(m, 10.0, {-3.0, 0.5, n}, {-5.0, 30.0, n}, o, co);
    stable = 0;
    for (const auto& p : pts) stable += p.unstable == 0 && p.max_re < 0;
    benchmark::DoNotOptimize(stable);
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
  // Process CPU time of both threads per chart: on an otherwise idle 2-core machine the wall
  // time is about half of it (the wall time above includes waiting for other processes).
  st.counters["cpu_s_per_chart"] = cpu / st.iterations();
  st.counters["idle_2core_wall_s"] = cpu / st.iterations() / 2.0;
  st.counters["points"] = static_cast<double>(n) * n;
  st.counters["stable"] = static_cast<double>(stable);
  st.counters["us_per_point_2threads"] =
      benchmark::Counter(static_cast<double>(n) * n * st.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Chart400_NoDelay(benchmark::State& st) { chart(st, 0.0, 0.0, 400); }
void BM_Chart400_Delay0_1(benchmark::State& st) { chart(st, 0.1, 0.0, 400); }
void BM_Chart400_Delay0_1_Filter0_05(benchmark::State& st) { chart(st, 0.1, 0.05, 400); }

}  // namespace

BENCHMARK(BM_Chart400_NoDelay)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_Chart400_Delay0_1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_Chart400_Delay0_1_Filter0_05)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
