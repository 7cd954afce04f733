// Histogram of a latency in microseconds (the loop's wake-up lateness, the link's round trip):
// 1 us bins up to kBins - 1 us, one overflow bin, the exact maximum. Fixed size, no allocation
// when recording (the loop's memory is locked). std only.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace rig_rt {

class LatencyHistogram {
 public:
  static constexpr int kBins = 20000;  // [us]

  void add(double us);
  void clear();
  std::uint64_t count() const { return n_; }
  // Quantile q in [0, 1] [us] (upper edge of its bin; the maximum for the overflow bin); 0 when
  // empty.
  double quantile(double q) const;
  double max() const { return n_ ? max_ : 0.0; }
  // "p50 12 us, p99 40 us, max 210 us (n 10000)"
  std::string summary() const;

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t n_ = 0;
  double max_ = 0.0;
};

}  // namespace rig_rt
