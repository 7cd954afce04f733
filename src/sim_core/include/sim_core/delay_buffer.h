// Time-true delay buffer: a ring buffer of time-stamped samples queried at t - tau.
//
// Contract (implemented in src/delay_buffer.cpp, tested in test/test_delay_buffer.cpp):
// - Fixed dimension and capacity chosen at construction; no allocation in push() or query().
// - push(t, v) rejects non-finite values and stamps that do not increase (returns false and
//   counts them); on overflow the oldest sample is overwritten.
// - query(t, tau, out) writes the value at t - tau: linear interpolation between the two samples
//   around it (or zero-order hold: the newest sample at or before t - tau). When t - tau is older
//   than the oldest sample, the oldest sample is used and the status says so (fallback). When
//   t - tau is newer than the newest sample, the newest sample is used (status kNewest).
#pragma once

#include <cstddef>
#include <vector>

namespace sim_core {

class DelayBuffer {
 public:
  enum class Interpolation { kLinear, kZeroOrderHold };
  enum class Status { kOk, kFallbackOldest, kNewest, kEmpty };

  // dim: values per sample; capacity: samples kept (size it as tau_max / dt_min + margin).
  DelayBuffer(std::size_t dim, std::size_t capacity,
              Interpolation interpolation = Interpolation::kLinear);

  // Capacity that holds tau_max [s] of history at a sample period of at least dt_min [s].
  static std::size_t capacityFor(double tau_max, double dt_min);

  bool push(double t, const double* value);               // t [s]
  Status query(double t, double tau, double* out) const;  // t, tau [s]; out has dim() values

  void clear();
  void setInterpolation(Interpolation i) { interpolation_ = i; }

  std::size_t dim() const { return dim_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return size_; }
  double oldestTime() const;  // [s]; NaN when empty
  double newestTime() const;  // [s]; NaN when empty
  std::size_t rejectedNonFinite() const { return rejected_non_finite_; }
  std::size_t rejectedNonIncreasing() const { return rejected_non_increasing_; }
  std::size_t fallbackCount() const { return fallbacks_; }  // queries answered by the fallback

 private:
  std::size_t dim_, capacity_;
  Interpolation interpolation_;
  std::vector<double> times_;   // capacity_
  std::vector<double> values_;  // capacity_ * dim_
  std::size_t head_ = 0;        // index of the oldest sample
  std::size_t size_ = 0;
  std::size_t rejected_non_finite_ = 0, rejected_non_increasing_ = 0;
  mutable std::size_t fallbacks_ = 0;
  mutable std::size_t hint_ = 0;  // slot of the last query's sample at or before t - tau
};

}  // namespace sim_core
