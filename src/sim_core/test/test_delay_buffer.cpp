// Tests of the time-true delay buffer. Expected values come from the signals themselves (ramp,
// sine) and from the interpolation-error bound of linear interpolation,
// |f - p1| <= h^2 / 8 max|f''| on a gap h, and of the zero-order hold, |f - f_k| <= h max|f'|.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "sim_core/delay_buffer.h"

// Allocation counter: replaces the global operator new of this test program.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace sim_core {
namespace {

using Status = DelayBuffer::Status;
using Interp = DelayBuffer::Interpolation;

TEST(DelayBuffer, ConstructionChecksArguments) {
  EXPECT_THROW(DelayBuffer(0, 10), std::invalid_argument);
  EXPECT_THROW(DelayBuffer(1, 1), std::invalid_argument);
  DelayBuffer b(3, 7);
  EXPECT_EQ(b.dim(), 3u);
  EXPECT_EQ(b.capacity(), 7u);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_TRUE(std::isnan(b.oldestTime()));
  EXPECT_TRUE(std::isnan(b.newestTime()));
}

TEST(DelayBuffer, CapacityForHoldsTauMax) {
  // tau_max / dt_min samples span tau_max; the sample at or before t - tau_max needs one more.
  EXPECT_GE(DelayBuffer::capacityFor(1.0, 1e-3), 1002u);
  EXPECT_LE(DelayBuffer::capacityFor(1.0, 1e-3), 1010u);
  EXPECT_GE(DelayBuffer::capacityFor(0.0, 1e-3), 2u);
  EXPECT_THROW(DelayBuffer::capacityFor(-1.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(DelayBuffer::capacityFor(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(DelayBuffer::capacityFor(std::nan(""), 1e-3), std::invalid_argument);
  EXPECT_THROW(DelayBuffer::capacityFor(1.0, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(DelayBuffer::capacityFor(1e6, 1e-9), std::invalid_argument);

  // A buffer of that capacity, filled at exactly dt_min, answers t - tau_max without fallback.
  const double tau_max = 0.25, dt = 1e-3;
  DelayBuffer b(1, DelayBuffer::capacityFor(tau_max, dt));
  double t = 0.0;
  for (int i = 0; i < 2000; ++i) {
    t = i * dt;
    const double v = t;
    ASSERT_TRUE(b.push(t, &v));
  }
  double out;
  EXPECT_EQ(b.query(t, tau_max, &out), Status::kOk);
  EXPECT_NEAR(out, t - tau_max, 1e-12);
}

TEST(DelayBuffer, EmptyQuery) {
  DelayBuffer b(2, 4);
  double out[2] = {7.0, 8.0};
  EXPECT_EQ(b.query(1.0, 0.1, out), Status::kEmpty);
  EXPECT_EQ(out[0], 7.0);  // untouched
  EXPECT_EQ(out[1], 8.0);
}

TEST(DelayBuffer, ExactDelayOnRamp) {
  // Linear interpolation reproduces a ramp exactly (up to rounding) for any tau.
  const double a[2] = {2.5, -0.75}, c[2] = {0.3, 1.0}, dt = 1e-3;
  DelayBuffer b(2, DelayBuffer::capacityFor(0.5, dt));
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * dt, v[2] = {a[0] * t + c[0], a[1] * t + c[1]};
    ASSERT_TRUE(b.push(t, v));
  }
  const double t = 1.0;
  for (double tau : {0.0, 1e-4, 0.0105, 0.1, 0.12345, 0.4999}) {
    double out[2];
    ASSERT_EQ(b.query(t, tau, out), Status::kOk) << tau;
    EXPECT_NEAR(out[0], a[0] * (t - tau) + c[0], 1e-12) << tau;
    EXPECT_NEAR(out[1], a[1] * (t - tau) + c[1], 1e-12) << tau;
  }
}

// Largest error of the delayed sine over a run; stamps from `stamps`.
struct SineRun {
  double max_err = 0.0;
  double bound = 0.0;
};

SineRun runSine(const std::vector<double>& stamps, double tau, double w, Interp interp) {
  DelayBuffer b(1, DelayBuffer::capacityFor(tau, 0.4e-3), interp);
  SineRun r;
  double max_gap = 0.0;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const double t = stamps[i], v = std::sin(w * t);
    EXPECT_TRUE(b.push(t, &v));
    if (i > 0) max_gap = std::max(max_gap, t - stamps[i - 1]);
    if (t - tau < stamps[0]) continue;  // not enough history yet
    double out;
    EXPECT_EQ(b.query(t, tau, &out), Status::kOk);
    r.max_err = std::max(r.max_err, std::fabs(out - std::sin(w * (t - tau))));
  }
  r.bound = interp == Interp::kLinear ? max_gap * max_gap / 8.0 * w * w : max_gap * w;
  return r;
}

TEST(DelayBuffer, SineAtConstantRateWithinInterpolationBound) {
  const double dt = 1e-3, w = 2.0 * M_PI * 3.0, tau = 0.0737;  // tau not a multiple of dt
  std::vector<double> stamps;
  for (int i = 0; i <= 3000; ++i) stamps.push_back(i * dt);
  const SineRun lin = runSine(stamps, tau, w, Interp::kLinear);
  EXPECT_LE(lin.max_err, lin.bound * (1.0 + 1e-9) + 1e-14);
  // t - tau falls 0.3 dt after a sample: theta (1 - theta) / 2 = 0.105 of h^2 max f'', close to
  // the bound 0.125, not trivially zero.
  EXPECT_GT(lin.max_err, 0.3 * lin.bound);
  const SineRun zoh = runSine(stamps, tau, w, Interp::kZeroOrderHold);
  EXPECT_LE(zoh.max_err, zoh.bound * (1.0 + 1e-9));
  EXPECT_GT(zoh.max_err, 0.2 * zoh.bound);  // tau is 0.3 dt past a sample: 0.3 h w
  EXPECT_GT(zoh.max_err, 10.0 * lin.max_err);
}

TEST(DelayBuffer, SineWithJitteredStamps) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> gap(0.5e-3, 1.5e-3);
  std::vector<double> stamps{0.0};
  while (stamps.back() < 3.0) stamps.push_back(stamps.back() + gap(rng));
  const double w = 2.0 * M_PI * 2.0;
  for (double tau : {0.0, 0.01, 0.1, 0.3}) {
    const SineRun lin = runSine(stamps, tau, w, Interp::kLinear);
    EXPECT_LE(lin.max_err, lin.bound * (1.0 + 1e-9) + 1e-14) << tau;
    const SineRun zoh = runSine(stamps, tau, w, Interp::kZeroOrderHold);
    EXPECT_LE(zoh.max_err, zoh.bound * (1.0 + 1e-9)) << tau;
  }
}

TEST(DelayBuffer, ZeroOrderHoldGivesSampleAtOrBefore) {
  DelayBuffer b(1, 8, Interp::kZeroOrderHold);
  for (int i = 0; i < 5; ++i) {  // stamps 0, 0.125, ... (exact in binary)
    const double v = 10.0 * i;
    b.push(0.125 * i, &v);
  }
  double out;
  EXPECT_EQ(b.query(0.5, 0.19, &out), Status::kOk);  // t - tau = 0.31 -> sample at 0.25
  EXPECT_DOUBLE_EQ(out, 20.0);
  EXPECT_EQ(b.query(0.5, 0.25, &out), Status::kOk);  // exactly on the sample at 0.25
  EXPECT_DOUBLE_EQ(out, 20.0);
  EXPECT_EQ(b.query(0.5, 0.0, &out), Status::kOk);  // exactly on the newest
  EXPECT_DOUBLE_EQ(out, 40.0);
  b.setInterpolation(Interp::kLinear);
  EXPECT_EQ(b.query(0.5, 0.19, &out), Status::kOk);
  EXPECT_NEAR(out, 20.0 + 10.0 * 0.06 / 0.125, 1e-12);
  EXPECT_EQ(b.query(0.5, 0.25, &out), Status::kOk);
  EXPECT_DOUBLE_EQ(out, 20.0);
}

TEST(DelayBuffer, TauChangedMidStream) {
  const double dt = 1e-3, slope = 3.0;
  DelayBuffer b(1, DelayBuffer::capacityFor(0.3, dt));
  int n_ok = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * dt, v = slope * t;
    ASSERT_TRUE(b.push(t, &v));
    // tau switches 0.05 -> 0.2 -> 0.0125 -> 0.3 along the stream.
    const double tau = t < 0.5 ? 0.05 : t < 1.0 ? 0.2 : t < 1.5 ? 0.0125 : 0.3;
    if (t - tau < 0.0) continue;
    double out;
    ASSERT_EQ(b.query(t, tau, &out), Status::kOk) << t;
    EXPECT_NEAR(out, slope * (t - tau), 1e-11) << t;
    ++n_ok;
  }
  EXPECT_GT(n_ok, 1900);
  EXPECT_EQ(b.fallbackCount(), 0u);
}

TEST(DelayBuffer, WrapAroundAtCapacity) {
  DelayBuffer b(2, 5);
  for (int i = 0; i < 12; ++i) {
    const double v[2] = {double(i), -double(i)};
    ASSERT_TRUE(b.push(i, v));
    EXPECT_EQ(b.size(), std::min<std::size_t>(i + 1, 5));
  }
  EXPECT_DOUBLE_EQ(b.oldestTime(), 7.0);
  EXPECT_DOUBLE_EQ(b.newestTime(), 11.0);
  double out[2];
  for (double tq : {7.0, 7.5, 8.25, 9.0, 10.9, 11.0}) {
    ASSERT_EQ(b.query(11.0, 11.0 - tq, out), Status::kOk) << tq;
    EXPECT_NEAR(out[0], tq, 1e-12);
    EXPECT_NEAR(out[1], -tq, 1e-12);
  }
  // Older than the oldest kept sample: the oldest, reported and counted.
  EXPECT_EQ(b.query(11.0, 5.0, out), Status::kFallbackOldest);
  EXPECT_DOUBLE_EQ(out[0], 7.0);
  EXPECT_EQ(b.fallbackCount(), 1u);
  // Ahead of the newest: the newest.
  EXPECT_EQ(b.query(12.0, 0.0, out), Status::kNewest);
  EXPECT_DOUBLE_EQ(out[0], 11.0);
  b.clear();
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.query(12.0, 0.0, out), Status::kEmpty);
}

TEST(DelayBuffer, FallbackBeforeHistoryIsFull) {
  DelayBuffer b(1, DelayBuffer::capacityFor(0.1, 1e-3));
  int fallbacks = 0;
  for (int i = 0; i <= 200; ++i) {
    const double t = i * 1e-3, v = 1.0 + t;
    b.push(t, &v);
    double out;
    const Status s = b.query(t, 0.1, &out);
    if (t < 0.1 - 1e-12) {
      EXPECT_EQ(s, Status::kFallbackOldest) << t;
      EXPECT_DOUBLE_EQ(out, 1.0);  // the oldest sample
      ++fallbacks;
    } else {
      EXPECT_EQ(s, Status::kOk) << t;
      EXPECT_NEAR(out, 1.0 + t - 0.1, 1e-12);
    }
  }
  EXPECT_EQ(b.fallbackCount(), std::size_t(fallbacks));
  EXPECT_GE(fallbacks, 99);
}

TEST(DelayBuffer, RejectsNonFiniteAndNonIncreasing) {
  DelayBuffer b(2, 4);
  const double ok[2] = {1.0, 2.0};
  const double nan_v[2] = {1.0, std::nan("")};
  const double inf_v[2] = {std::numeric_limits<double>::infinity(), 0.0};
  EXPECT_TRUE(b.push(1.0, ok));
  EXPECT_FALSE(b.push(2.0, nan_v));
  EXPECT_FALSE(b.push(2.0, inf_v));
  EXPECT_FALSE(b.push(std::nan(""), ok));
  EXPECT_FALSE(b.push(std::numeric_limits<double>::infinity(), ok));
  EXPECT_EQ(b.rejectedNonFinite(), 4u);
  EXPECT_FALSE(b.push(1.0, ok));  // equal stamp
  EXPECT_FALSE(b.push(0.5, ok));  // older stamp
  EXPECT_EQ(b.rejectedNonIncreasing(), 2u);
  EXPECT_EQ(b.size(), 1u);
  EXPECT_DOUBLE_EQ(b.newestTime(), 1.0);
  EXPECT_TRUE(b.push(1.5, ok));
  EXPECT_EQ(b.size(), 2u);
  // A NaN query time does not read garbage: it answers with the newest sample.
  double out[2];
  EXPECT_EQ(b.query(std::nan(""), 0.0, out), Status::kNewest);
  EXPECT_DOUBLE_EQ(out[1], 2.0);
}

TEST(DelayBuffer, NoAllocationOnPushAndQuery) {
  DelayBuffer b(3, DelayBuffer::capacityFor(0.2, 1e-3));
  double v[3], out[3], sum = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 5000; ++i) {  // wraps around several times
    const double t = i * 1e-3;
    v[0] = t;
    v[1] = -t;
    v[2] = std::sin(t);
    b.push(t, v);
    b.query(t, 0.1234, out);
    b.query(t, 0.5, out);  // fallback path
    sum += out[0];
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace sim_core
