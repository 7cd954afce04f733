// Rightmost roots of the "Speed" system (Google Benchmark): 10 states, delays 0.1, 0.25
// and 0.5 s, rank-2 delayed terms, stable. The low-rank multi-delay collocation (histories of
// C_k x only, each on its own interval) against the textbook full collocation of the whole state
// on [-0.5, 0] (n (N + 1)), both with the same Newton refinement, spurious-root rule and
// convergence criterion (the same accuracy). The ratio of the two times, measured in this run,
// is printed at the end (target <= 1/5). The system is the committed file
// systems/bench_10x3.yaml.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/system_file.h"
#include "delay_stability/tool_process.h"

using delay_stability::MultiDelayDde;
using delay_stability::MultiDelayOptions;
using delay_stability::MultiDelayResult;

namespace {

// The system file systems/bench_10x3.yaml (found through ROS_PACKAGE_PATH or CMAKE_PREFIX_PATH,
// as the tools find their data; test_system_file checks its numbers), loaded once.
MultiDelayDde bench10x3() {
  static const MultiDelayDde s =
      delay_stability::SystemFile::load(
          delay_stability::findPackageFile("delay_stability", "systems/bench_10x3.yaml"))
          .at()
          .dde;
  return s;
}

MultiDelayResult solve(const MultiDelayDde& s, bool full) {
  MultiDelayOptions o;
  o.count = 6;
  return full ? rightmostRootsFull(s, o) : rightmostRoots(s, o);
}

// Varies one entry a little from call to call so that nothing is cached between calls.
void run(benchmark::State& st, bool full) {
  MultiDelayDde s = bench10x3();
  const double a = s.A0(0, 0);
  long i = 0;
  for (auto _ : st) {
    s.A0(0, 0) = a * (1.0 + 1e-4 * (i++ % 100));
    const MultiDelayResult r = solve(s, full);
    benchmark::DoNotOptimize(r.max_re);
  }
  const MultiDelayResult r = solve(bench10x3(), full);
  st.counters["N"] = r.nodes_used;
  st.counters["size"] = r.size;
  st.counters["converged"] = r.converged ? 1 : 0;
}

void BM_Bench10x3_LowRank(benchmark::State& st) { run(st, false); }
void BM_Bench10x3_FullNp1(benchmark::State& st) { run(st, true); }

}  // namespace

BENCHMARK(BM_Bench10x3_LowRank)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bench10x3_FullNp1)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  // The ratio measured in this run, and the agreement of the two methods' roots. The two
  // methods alternate in rounds of 30 calls each (warm caches within a round, as in a chart), so
  // that a change of the machine's load during the measurement falls on both alike.
  const MultiDelayDde s = bench10x3();
  const int rounds = 10, per = 30, reps = rounds * per;
  double d = 0.0, a = 0.0, b = 0.0;
  for (int k = 0; k < rounds; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < per; ++i) d += solve(s, false).max_re;
    const auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < per; ++i) d -= solve(s, true).max_re;
    const auto t2 = std::chrono::steady_clock::now();
    a += std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
    b += std::chrono::duration<double, std::micro>(t2 - t1).count() / reps;
  }
  const MultiDelayResult lr = solve(s, false), fu = solve(s, true);
  double diff = 0.0;
  for (std::size_t i = 0; i < std::min(lr.roots.size(), fu.roots.size()); ++i)
    diff = std::max(diff, std::abs(lr.roots[i] - fu.roots[i]));
  std::printf(
      "bench 10x3: low rank (size %d) %.1f us, full n(N+1) (size %d) %.1f us, ratio %.3f "
      "(target <= 0.2); max_re %.12f, converged %d/%d, max |root difference| %.1e, "
      "difference of summed max_re %.1e\n",
      lr.size, a, fu.size, b, a / b, lr.max_re, lr.converged, fu.converged, diff, d);
  benchmark::Shutdown();
  return 0;
}
