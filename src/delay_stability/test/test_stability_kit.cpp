// The generic pieces of delay_stability around the root engine: the parallel-for, the progress
// line, the grid axis and the Nelder-Mead / max-Re minimiser. Expected values come from closed
// forms (sums of indices, minima of quadratics and of a max of affine functions).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "delay_stability/grid_axis.h"
#include "delay_stability/max_re_minimiser.h"
#include "delay_stability/parallel_for.h"
#include "sim_core/param_map.h"

using namespace delay_stability;

TEST(ParallelFor, EveryIndexOnceOnEveryThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    for (long n : {0L, 1L, 7L, 1000L}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      std::atomic<long> sum{0};
      parallelFor(n, threads, [&](long i) {
        ++hits[static_cast<std::size_t>(i)];
        sum += i;
      });
      for (long i = 0; i < n; ++i) EXPECT_EQ(hits[static_cast<std::size_t>(i)], 1) << i;
      EXPECT_EQ(sum, n * (n - 1) / 2);
    }
  }
}

TEST(ParallelFor, ProgressIsSerialisedAndEndsAtTheTotal) {
  std::vector<long> seen;
  long last_total = 0;
  std::atomic<int> inside{0};
  bool overlapped = false;
  parallelFor(
      50, 3, [](long) {},
      [&](long done, long total) {
        if (++inside > 1) overlapped = true;
        seen.push_back(done);
        last_total = total;
        --inside;
      },
      4);
  EXPECT_FALSE(overlapped);
  ASSERT_EQ(seen.size(), 50u);
  EXPECT_EQ(last_total, 200);
  const std::set<long> distinct(seen.begin(), seen.end());
  EXPECT_EQ(distinct.size(), 50u);
  EXPECT_EQ(*distinct.rbegin(), 200);
}

TEST(ParallelFor, TheFirstExceptionReachesTheCallerAndStopsTheWork) {
  for (int threads : {1, 2, 4}) {
    std::atomic<long> ran{0};
    try {
      parallelFor(100000, threads, [&](long i) {
        ++ran;
        if (i == 10) throw std::domain_error("item 10");
      });
      FAIL() << "no exception";
    } catch (const std::domain_error& e) {
      EXPECT_STREQ(e.what(), "item 10");
    }
    EXPECT_LT(ran, 100000) << threads;  // the hand-out stopped
  }
}

TEST(ProgressEta, PrintsDoneTotalAndEta) {
  std::ostringstream out;
  ProgressEta p(out, "chart", "points", std::chrono::milliseconds(0));
  p(5, 10);
  p(10, 10);
  EXPECT_NE(out.str().find("chart: 5/10 points (50.0%)"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("chart: 10/10 points (100.0%)"), std::string::npos);
  EXPECT_NE(out.str().find("ETA"), std::string::npos);
}

TEST(GridAxis, ParsesAndRejects) {
  const GridAxis a = parseAxis("-3:1:5", "py");
  EXPECT_EQ(a.n, 5);
  EXPECT_DOUBLE_EQ(a.at(0), -3.0);
  EXPECT_DOUBLE_EQ(a.at(4), 1.0);
  EXPECT_DOUBLE_EQ(a.at(1), -2.0);
  EXPECT_DOUBLE_EQ(parseAxis("2:9:1", "x").at(0), 2.0);
  for (const char* bad : {"1:2", "1:2:0", "1:2:2.5", "a:2:3", "1:nan:3", "1:2:3:4"}) {
    try {
      parseAxis(bad, "py");
      FAIL() << bad;
    } catch (const sim_core::ParamError& e) {
      EXPECT_EQ(e.key(), "py");
    }
  }
}

TEST(NelderMead, FindsTheMinimumOfAQuadratic) {
  int evals = 0;
  auto f = [](double x, double y) {
    return (x - 1.5) * (x - 1.5) + 3.0 * (y + 0.25) * (y + 0.25) + 0.5 * (x - 1.5) * (y + 0.25);
  };
  const Vertex v = nelderMead(f, 0.0, 0.0, 0.5, 0.5, 1e-10, 1e-10, 2000, evals);
  EXPECT_NEAR(v.x, 1.5, 1e-6);
  EXPECT_NEAR(v.y, -0.25, 1e-6);
  EXPECT_GT(evals, 3);
  EXPECT_LE(evals, 2000 + 3);
}

TEST(MinimiseMaxRe, MinimumOfAMaxOfAffineFunctions) {
  // f = max(x + y, -x + 2y, -2y - 1): the three planes meet where x + y = -x + 2y = -2y - 1,
  // i.e. y = 2x and x + 2x = -4x - 1: x = -1/7, y = -2/7, f = -3/7 (a non-smooth minimum).
  MaxReProblem p;
  p.f = [](double x, double y) { return std::max({x + y, -x + 2 * y, -2 * y - 1}); };
  p.roots = [](double x, double y) {  // the three planes as "roots", rightmost first
    std::vector<double> v = {x + y, -x + 2 * y, -2 * y - 1};
    std::sort(v.rbegin(), v.rend());
    return std::vector<std::complex<double>>(v.begin(), v.end());
  };
  const OptimumResult r = minimiseMaxRe(p, {-1.0, 1.0, -1.0, 1.0});
  EXPECT_NEAR(r.f, -3.0 / 7.0, 1e-6);
  EXPECT_NEAR(r.x, -1.0 / 7.0, 1e-4);
  EXPECT_NEAR(r.y, -2.0 / 7.0, 1e-4);
  EXPECT_THROW(minimiseMaxRe(p, {1.0, -1.0, -1.0, 1.0}), std::invalid_argument);
}
