// Per-point cost of the rightmost root (Google Benchmark): 6-state car-trailer with delay,
// 2-state loop of paper 003, no delay, and the textbook n(N+1) collocation at the same N and the
// same Newton refinement (same accuracy; the speed-up ratio is printed at the end).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>

#include "delay_stability/dde_roots.h"
#include "trailer_control/trailer_stability.h"

using namespace trailer_control;

namespace {

delay_stability::RankOneDde trailer(double tau, double dPY = 0.0) {
  const TrailerStability m(trailer_model::CarTrailerParams::table1(), -1.0);
  LoopOptions o;
  o.tau = tau;
  return m.closedLoop({-0.6566 + dPY, 6.182, 10.0}, o);
}

delay_stability::RankOneDde twoState(double tau) {
  const double ms = 1475, Iz = 2400, a = 1.206, b = 1.434, Cf = 121778, Cr = 105810, u = 15;
  delay_stability::RankOneDde s;
  s.A = Eigen::MatrixXd(2, 2);
  s.A << -(Cf + Cr) / (ms * u), -(u + (Cf * a - Cr * b) / (ms * u)), -(Cf * a - Cr * b) / (Iz * u),
      -(Cf * a * a + Cr * b * b) / (Iz * u);
  s.b = Eigen::Vector2d(0, 1);
  s.k = Eigen::Vector2d(20.0, -5.0);
  s.tau = tau;
  return s;
}

// Varies the gain a little from call to call so that nothing is cached between calls.
void run(benchmark::State& st, delay_stability::RankOneDde s, bool full) {
  delay_stability::RootOptions o;
  o.count = 1;
  const double k0 = s.k[s.k.size() > 3 ? 3 : 0];
  long i = 0;
  for (auto _ : st) {
    s.k[s.k.size() > 3 ? 3 : 0] = k0 * (1.0 + 1e-4 * (i++ % 100));
    const delay_stability::RootResult r = full ? rightmostRootsFull(s, o) : rightmostRoots(s, o);
    benchmark::DoNotOptimize(r.max_re);
  }
  const delay_stability::RootResult r = rightmostRoots(s, o);
  st.counters["N"] = r.nodes_used;
}

void BM_Trailer6_Delay0_1_RankOne(benchmark::State& st) { run(st, trailer(0.1), false); }
void BM_Trailer6_Delay0_1_FullNp1(benchmark::State& st) { run(st, trailer(0.1), true); }
void BM_Trailer6_Delay0_3_RankOne(benchmark::State& st) { run(st, trailer(0.3), false); }
void BM_Trailer6_Delay0_3_FullNp1(benchmark::State& st) { run(st, trailer(0.3), true); }
void BM_Trailer6_NoDelay(benchmark::State& st) { run(st, trailer(0.0), false); }
void BM_TwoState_Delay0_2_RankOne(benchmark::State& st) { run(st, twoState(0.2), false); }
void BM_TwoState_Delay0_2_FullNp1(benchmark::State& st) { run(st, twoState(0.2), true); }

}  // namespace

BENCHMARK(BM_Trailer6_Delay0_1_RankOne)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trailer6_Delay0_1_FullNp1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trailer6_Delay0_3_RankOne)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trailer6_Delay0_3_FullNp1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trailer6_NoDelay)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoState_Delay0_2_RankOne)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoState_Delay0_2_FullNp1)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  // Speed-up ratio measured in this run (same N, same Newton refinement, same accuracy).
  for (double tau : {0.1, 0.3}) {
    delay_stability::RankOneDde s = trailer(tau);
    delay_stability::RootOptions o;
    o.count = 1;
    const int reps = 3000;
    double d = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) d += rightmostRoots(s, o).max_re;
    auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) d -= rightmostRootsFull(s, o).max_re;
    auto t2 = std::chrono::steady_clock::now();
    const double a = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
    const double b = std::chrono::duration<double, std::micro>(t2 - t1).count() / reps;
    std::printf(
        "tau = %.2f s: rank-one (n+N) %.1f us, full n(N+1) %.1f us, speed-up %.1fx "
        "(difference of summed max_re %.1e)\n",
        tau, a, b, b / a, d);
  }
  benchmark::Shutdown();
  return 0;
}
