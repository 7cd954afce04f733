// Exact boundaries and delay-margin maps of the full-scale car-trailer (Google Benchmark): one
// chart window traced with delay (curves only, and with the regions counted by the engine), and a
// 400 x 400 margin map on 2 threads.
#include <benchmark/benchmark.h>

#include <ctime>

#include "trailer_control/trailer_boundary.h"

using namespace trailer_control;

namespace {

const delay_stability::GainWindow kWindow{-3.0, 0.5, -5.0, 30.0};

void boundary(benchmark::State& st, LoopOptions o, bool regions) {
  const TrailerStability m(trailer_model::CarTrailerParams::table1(), -1.0);
  long points = 0, evals = 0;
  for (auto _ : st) {
    const TrailerBoundary b = trailerBoundary(m, 10.0, o, kWindow, regions);
    points = 0;
    for (const auto& c : b.curves) points += static_cast<long>(c.points.size());
    evals = b.stats.evaluations;
    benchmark::DoNotOptimize(points);
  }
  st.counters["points"] = static_cast<double>(points);
  st.counters["evaluations"] = static_cast<double>(evals);
}

void BM_Boundary_Delay0_1(benchmark::State& st) { boundary(st, {0.1, 0.0, 0.0, 0.0}, false); }
void BM_Boundary_Delay0_1_Regions(benchmark::State& st) {
  boundary(st, {0.1, 0.0, 0.0, 0.0}, true);
}
void BM_Boundary_Delay0_1_Filter_Lag(benchmark::State& st) {
  boundary(st, {0.1, 0.05, 0.0, 0.05}, false);
}
void BM_Boundary_Sampled0_05_Delay0_08(benchmark::State& st) {
  boundary(st, {0.08, 0.0, 0.05, 0.0}, false);
}

void BM_MarginMap400(benchmark::State& st) {
  const TrailerStability m(trailer_model::CarTrailerParams::table1(), -1.0);
  const delay_stability::MarginMap map(trailerAffineLoop(m, 10.0, {}));
  std::vector<double> xs, ys;
  for (int i = 0; i < 400; ++i) {
    xs.push_back(-3.0 + 3.5 * i / 399.0);
    ys.push_back(-5.0 + 35.0 * i / 399.0);
  }
  long stable = 0;
  timespec c0, c1;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  for (auto _ : st) {
    const auto pts = map.grid(xs, ys, 2);
    stable = 0;
    for (const auto& p : pts) stable += p.tau_margin > 0.0;
    benchmark::DoNotOptimize(stable);
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
  st.counters["cpu_s_per_map"] = cpu / st.iterations();
  st.counters["idle_2core_wall_s"] = cpu / st.iterations() / 2.0;
  st.counters["stable_points"] = static_cast<double>(stable);
}

}  // namespace

BENCHMARK(BM_Boundary_Delay0_1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Boundary_Delay0_1_Regions)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Boundary_Delay0_1_Filter_Lag)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Boundary_Sampled0_05_Delay0_08)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MarginMap400)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

BENCHMARK_MAIN();
