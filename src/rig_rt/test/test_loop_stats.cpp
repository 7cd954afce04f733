// LatencyHistogram quantiles against a sorted reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rig_rt/loop_stats.h"

using rig_rt::LatencyHistogram;

TEST(LatencyHistogram, QuantilesMatchTheSortedSamplesToOneBin) {
  std::mt19937 g(4);
  std::exponential_distribution<double> e(1.0 / 30.0);  // mean 30 us
  LatencyHistogram h;
  std::vector<double> v;
  for (int i = 0; i < 100000; ++i) {
    const double x = e(g);
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double ref = v[static_cast<std::size_t>(std::ceil(q * v.size())) - 1];
    EXPECT_GE(h.quantile(q), ref) << q;
    EXPECT_LE(h.quantile(q), ref + 1.0) << q;
  }
  EXPECT_EQ(h.max(), v.back());
  EXPECT_EQ(h.count(), 100000u);
}

TEST(LatencyHistogram, OverflowNegativeAndEmpty) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantile(0.5), 0.0);
  h.add(-5.0);
  h.add(std::nan(""));
  h.add(1e6);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.quantile(0.5), 1.0);  // the two on-time samples fall in the first bin
  EXPECT_EQ(h.quantile(1.0), 1e6);
  h.clear();
  EXPECT_EQ(h.count(), 0u);
}
