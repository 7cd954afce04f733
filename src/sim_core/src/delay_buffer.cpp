#include "sim_core/delay_buffer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sim_core {

DelayBuffer::DelayBuffer(std::size_t dim, std::size_t capacity, Interpolation interpolation)
    : dim_(dim), capacity_(capacity), interpolation_(interpolation) {
  if (dim == 0) throw std::invalid_argument("DelayBuffer: dim must be at least 1, got 0");
  if (capacity < 2) {
    throw std::invalid_argument(
        "DelayBuffer: capacity must be at least 2 (two samples to "
        "interpolate between), got " +
        std::to_string(capacity));
  }
  times_.assign(capacity_, 0.0);
  values_.assign(capacity_ * dim_, 0.0);
}

std::size_t DelayBuffer::capacityFor(double tau_max, double dt_min) {
  if (!std::isfinite(tau_max) || tau_max < 0.0) {
    throw std::invalid_argument("DelayBuffer::capacityFor: tau_max = " + std::to_string(tau_max) +
                                " must be finite and >= 0 [s]");
  }
  if (!std::isfinite(dt_min) || dt_min <= 0.0) {
    throw std::invalid_argument("DelayBuffer::capacityFor: dt_min = " + std::to_string(dt_min) +
                                " must be finite and > 0 [s]");
  }
  const double n = std::ceil(tau_max / dt_min);
  if (n > 1e8) {
    throw std::invalid_argument("DelayBuffer::capacityFor: tau_max / dt_min = " +
                                std::to_string(n) + " samples is more than 1e8");
  }
  // The sample at or before t - tau_max plus the newest, plus one for a stamp that arrives a
  // little early (jitter): n + 3.
  return static_cast<std::size_t>(n) + 3;
}

bool DelayBuffer::push(double t, const double* value) {
  bool finite = std::isfinite(t);
  for (std::size_t j = 0; j < dim_ && finite; ++j) finite = std::isfinite(value[j]);
  if (!finite) {
    ++rejected_non_finite_;
    return false;
  }
  if (size_ > 0 && !(t > newestTime())) {
    ++rejected_non_increasing_;
    return false;
  }
  std::size_t slot;
  if (size_ < capacity_) {
    slot = head_ + size_;
    if (slot >= capacity_) slot -= capacity_;
    ++size_;
  } else {  // full: overwrite the oldest
    slot = head_;
    head_ = head_ + 1 == capacity_ ? 0 : head_ + 1;
  }
  times_[slot] = t;
  double* dst = &values_[slot * dim_];
  for (std::size_t j = 0; j < dim_; ++j) dst[j] = value[j];
  return true;
}

DelayBuffer::Status DelayBuffer::query(double t, double tau, double* out) const {
  if (size_ == 0) return Status::kEmpty;
  auto phys = [this](std::size_t i) {  // logical index (0 = oldest) -> slot
    const std::size_t s = head_ + i;
    return s >= capacity_ ? s - capacity_ : s;
  };
  auto copy = [this, out](std::size_t slot) {
    const double* src = &values_[slot * dim_];
    for (std::size_t j = 0; j < dim_; ++j) out[j] = src[j];
  };
  const double tq = t - tau;
  const std::size_t newest = phys(size_ - 1);
  // Non-finite query times (NaN t or tau) answer with the newest sample, like a query ahead.
  if (!std::isfinite(tq) || tq > times_[newest]) {
    copy(newest);
    return Status::kNewest;
  }
  const std::size_t oldest = phys(0);
  if (tq < times_[oldest]) {
    copy(oldest);
    ++fallbacks_;
    return Status::kFallbackOldest;
  }
  // Last logical index lo with time(lo) <= tq (exists, since time(0) <= tq; unique, since the
  // stamps increase).
  std::size_t lo = 0, hi = size_ - 1;  // invariant: time(lo) <= tq, and tq < time(hi) or lo==hi
  if (times_[newest] <= tq) {
    lo = size_ - 1;
  } else {
    // A loop queries t - tau a little later each time: start from the previous answer when it
    // is still at or before tq and look at the next samples, else (or then) bisect.
    const std::size_t h = hint_ >= head_ ? hint_ - head_ : hint_ + capacity_ - head_;
    if (h < size_ && times_[phys(h)] <= tq) {
      lo = h;
      for (int i = 0; i < 2 && hi - lo > 1 && times_[phys(lo + 1)] <= tq; ++i) ++lo;
      if (hi - lo > 1 && tq < times_[phys(lo + 1)]) hi = lo + 1;
    }
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (times_[phys(mid)] <= tq) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
  }
  const std::size_t a = phys(lo);
  hint_ = a;
  if (interpolation_ == Interpolation::kZeroOrderHold || lo == size_ - 1 || times_[a] == tq) {
    copy(a);
    return Status::kOk;
  }
  const std::size_t b = phys(lo + 1);
  const double w = (tq - times_[a]) / (times_[b] - times_[a]);  // in [0, 1)
  const double* va = &values_[a * dim_];
  const double* vb = &values_[b * dim_];
  for (std::size_t j = 0; j < dim_; ++j) out[j] = va[j] + w * (vb[j] - va[j]);
  return Status::kOk;
}

void DelayBuffer::clear() {
  head_ = 0;
  size_ = 0;
}

double DelayBuffer::oldestTime() const {
  return size_ == 0 ? std::numeric_limits<double>::quiet_NaN() : times_[head_];
}

double DelayBuffer::newestTime() const {
  if (size_ == 0) return std::numeric_limits<double>::quiet_NaN();
  std::size_t s = head_ + size_ - 1;
  if (s >= capacity_) s -= capacity_;
  return times_[s];
}

}  // namespace sim_core
