#include "rig_rt/loop_stats.h"

#include <cmath>
#include <cstdio>

namespace rig_rt {

void LatencyHistogram::add(double us) {
  if (!(us >= 0.0)) us = 0.0;  // early wake-ups and NaN count as on time
  const double b = std::floor(us);
  const int i = b >= kBins ? kBins : static_cast<int>(b);
  ++bins_[i];
  ++n_;
  if (us > max_) max_ = us;
}

void LatencyHistogram::clear() {
  bins_.fill(0);
  n_ = 0;
  max_ = 0.0;
}

double LatencyHistogram::quantile(double q) const {
  if (n_ == 0) return 0.0;
  if (q < 0.0) q = 0.0;
  if (q > 1.0) q = 1.0;
  // The smallest bin whose cumulative count reaches ceil(q n) (at least 1).
  std::uint64_t need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n_)));
  if (need == 0) need = 1;
  std::uint64_t sum = 0;
  for (int i = 0; i <= kBins; ++i) {
    sum += bins_[i];
    if (sum >= need) return i == kBins ? max_ : std::fmin(i + 1.0, max_);
  }
  return max_;
}

std::string LatencyHistogram::summary() const {
  char b[160];
  std::snprintf(b, sizeof b, "p50 %.0f us, p99 %.0f us, max %.0f us (n %llu)", quantile(0.5),
                quantile(0.99), max(), static_cast<unsigned long long>(n_));
  return b;
}

}  // namespace rig_rt
