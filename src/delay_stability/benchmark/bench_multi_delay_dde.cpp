// Rightmost roots of the "Speed" system (Google Benchmark): 10 states, delays 0.1, 0.25
// and 0.5 s, rank-2 delayed terms, stable. The low-rank multi-delay collocation (histories of
// C_k x only, each on its own interval) against the textbook full collocation of the whole state
// on [-0.5, 0] (n (N + 1)), both with the same Newton refinement, spurious-root rule and
// convergence criterion (the same accuracy). The ratio of the two times, measured in this run,
// is printed at the end (target <= 1/5). The matrices are written out below (a later system
// file, systems/bench_10x3.yaml, holds the same numbers).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "delay_stability/multi_delay_dde.h"

using delay_stability::MultiDelayDde;
using delay_stability::MultiDelayOptions;
using delay_stability::MultiDelayResult;

namespace {

MultiDelayDde bench10x3() {
  MultiDelayDde s;
  s.A0 = Eigen::MatrixXd::Zero(10, 10);
  const double diag[] = {-0.6, -0.75, -0.9, -1.05, -1.2, -1.35, -1.5, -1.65, -1.8, -1.95};
  const double up[] = {0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45, 0.4};
  const double down[] = {-0.5, -0.54, -0.58, -0.62, -0.66, -0.7, -0.74, -0.78, -0.82};
  for (int i = 0; i < 10; ++i) s.A0(i, i) = diag[i];
  for (int i = 0; i < 9; ++i) {
    s.A0(i, i + 1) = up[i];
    s.A0(i + 1, i) = down[i];
  }
  s.A0(0, 9) = 0.3;
  s.A0(9, 0) = -0.2;
  // B_k^T (2 x 10) and C_k (2 x 10) of the delays 0.1, 0.25, 0.5 s.
  const double Bt[3][2][10] = {{{0.42, 0.21, -0.48, -0.09, 0.5, -0.04, -0.49, 0.16, 0.45, -0.28},
                                {0.4, 0.25, -0.09, -0.36, -0.36, -0.08, 0.25, 0.4, 0.24, -0.1}},
                               {{0.45, -0.26, -0.39, 0.36, 0.29, -0.44, -0.18, 0.49, 0.05, -0.5},
                                {-0.17, -0.39, -0.32, 0.0, 0.31, 0.39, 0.18, -0.17, -0.39, -0.31}},
                               {{0.07, -0.5, 0.06, 0.48, -0.18, -0.44, 0.3, 0.36, -0.39, -0.26},
                                {-0.26, 0.07, 0.35, 0.37, 0.1, -0.24, -0.4, -0.26, 0.08, 0.36}}};
  const double C[3][2][10] = {{{0.6, 0.27, -0.35, -0.59, -0.18, 0.43, 0.57, 0.09, -0.49, -0.53},
                               {0.15, 0.42, 0.5, 0.34, 0.02, -0.31, -0.49, -0.44, -0.19, 0.16}},
                              {{0.53, -0.02, -0.54, -0.47, 0.11, 0.58, 0.41, -0.2, -0.6, -0.34},
                               {0.48, 0.45, 0.21, -0.13, -0.41, -0.5, -0.35, -0.04, 0.29, 0.48}},
                              {{0.32, -0.3, -0.6, -0.24, 0.38, 0.59, 0.15, -0.45, -0.56, -0.06},
                               {0.37, 0.07, -0.26, -0.48, -0.46, -0.23, 0.11, 0.4, 0.5, 0.37}}};
  const double tau[] = {0.1, 0.25, 0.5};
  for (int k = 0; k < 3; ++k) {
    delay_stability::DelayTerm t;
    t.tau = tau[k];
    t.A = Eigen::MatrixXd::Zero(10, 10);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) t.A(i, j) = Bt[k][0][i] * C[k][0][j] + Bt[k][1][i] * C[k][1][j];
    s.terms.push_back(t);  // rank 2, found by the SVD
  }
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
