// RK4 steps per second of the car-trailer model, single core (target >= 2,000,000 steps/s).
#include <benchmark/benchmark.h>

#include "trailer_model/car_trailer_simulator.h"

using namespace trailer_model;

static void BM_Rk4Step(benchmark::State& st) {
  SimulatorSettings s;
  s.V = -1.0;
  s.jackknife_limit = 3.0;
  CarTrailerSimulator sim(CarTrailerParams::table1(), s);
  State x0 = State::Zero();
  x0[kPsi2] = 0.01;
  sim.reset(x0, 0.0);
  double delta = 0.0;
  for (auto _ : st) {
    sim.step(delta);
    delta = -0.01 * sim.state()[kPsi2];  // keeps the state bounded and the work data-dependent
    benchmark::DoNotOptimize(sim.state());
  }
  st.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Rk4Step);

static void BM_Derivative(benchmark::State& st) {
  const CarTrailerModel m(CarTrailerParams::table1());
  State x;
  x << 1, 0.1, 0.05, 0.1, 0.01, 0.02, 0.03;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(m.derivative(x, 0.01, -1.0));
  }
}
BENCHMARK(BM_Derivative);

BENCHMARK_MAIN();
