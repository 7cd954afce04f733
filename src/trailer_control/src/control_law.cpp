#include "trailer_control/control_law.h"

#include <algorithm>
#include <cmath>

namespace trailer_control {

using sim_core::checkedChoice;
using sim_core::checkedInt;
using sim_core::checkedParam;
using sim_core::checkValue;
using sim_core::ParamError;
using sim_core::ParamMap;
using sim_core::Range;

double ReferencePath::at(double t) const {
  if (kind == Kind::kStraight) return Y0;
  double s = (t - start) / duration;
  if (!(s > 0.0)) return Y0;  // also NaN t
  if (s >= 1.0) return Y0 + width;
  return Y0 + width * s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

void ReferencePath::validate() const {
  checkValue("reference/Y0", Y0, Range::closed(-1e4, 1e4));
  if (kind == Kind::kLaneChange) {
    checkValue("reference/width", width, Range::closed(-1e3, 1e3));
    checkValue("reference/duration", duration, {0.0, 1e5, true, false});
    checkValue("reference/start", start, Range::closed(-1e9, 1e9));
  }
}

void validate(const ControlSettings& s, double tau_max) {
  checkValue("tau_max", tau_max, Range::closed(0.0, 100.0));
  checkValue("P_Y", s.P_Y, ControlLimits::gain());
  checkValue("P_psi1", s.P_psi1, ControlLimits::gain());
  checkValue("P_psi2", s.P_psi2, ControlLimits::gain());
  if (std::isfinite(s.tau) && s.tau > tau_max) {
    throw ParamError("tau", "parameter 'tau' = " + std::to_string(s.tau) +
                                " is larger than tau_max = " + std::to_string(tau_max) +
                                " (the delay buffer's size); allowed: " +
                                ControlLimits::tau(tau_max).describe());
  }
  checkValue("tau", s.tau, ControlLimits::tau(tau_max));
  checkValue("T_f", s.T_f, ControlLimits::filter());
  checkValue("T_s", s.T_s, ControlLimits::period());
  checkValue("steering_limit", s.steering_limit, ControlLimits::steeringLimit());
  checkValue("steering_rate_limit", s.steering_rate_limit, ControlLimits::rateLimit());
}

ControlSettings controlSettingsFromMap(const ParamMap& map, double tau_max,
                                       const ControlSettings& d) {
  ControlSettings s = d;
  s.P_Y = checkedParam(map, "P_Y", ControlLimits::gain(), d.P_Y);
  s.P_psi1 = checkedParam(map, "P_psi1", ControlLimits::gain(), d.P_psi1);
  s.P_psi2 = checkedParam(map, "P_psi2", ControlLimits::gain(), d.P_psi2);
  s.tau = checkedParam(map, "tau", Range::nonNegative(), d.tau);
  s.T_f = checkedParam(map, "T_f", ControlLimits::filter(), d.T_f);
  s.T_s = checkedParam(map, "T_s", ControlLimits::period(), d.T_s);
  s.steering_limit =
      checkedParam(map, "steering_limit", ControlLimits::steeringLimit(), d.steering_limit);
  s.steering_rate_limit =
      checkedParam(map, "steering_rate_limit", ControlLimits::rateLimit(), d.steering_rate_limit);
  s.enable = checkedParam(map, "enable", Range::closed(0.0, 1.0), d.enable ? 1.0 : 0.0) != 0.0;
  // 'linear' | 'zoh', or the dynamic_reconfigure enum (0 | 1) that its server keeps on the
  // parameter server, so that a restarted node takes the reconfigured value.
  const bool linear =
      map.has("interpolation")
          ? checkedInt(map, "interpolation", 0, 1, 0) == 0
          : checkedChoice(map, "interpolation", {"linear", "zoh"},
                          d.interpolation == sim_core::DelayBuffer::Interpolation::kLinear
                              ? "linear"
                              : "zoh") == "linear";
  s.interpolation = linear ? sim_core::DelayBuffer::Interpolation::kLinear
                           : sim_core::DelayBuffer::Interpolation::kZeroOrderHold;
  validate(s, tau_max);
  return s;
}

ReferencePath referenceFromMap(const ParamMap& map, double speed) {
  ReferencePath r;
  r.kind = checkedChoice(map, "reference/type", {"straight", "lane_change"},
                         r.kind == ReferencePath::Kind::kStraight ? "straight" : "lane_change") ==
                   "straight"
               ? ReferencePath::Kind::kStraight
               : ReferencePath::Kind::kLaneChange;
  r.Y0 = checkedParam(map, "reference/Y0", Range::closed(-1e4, 1e4), 0.0);
  // Known for a straight reference too (only a lane change reads them).
  map.declare({"reference/width", "reference/start", "reference/duration", "reference/length"});
  if (r.kind == ReferencePath::Kind::kLaneChange) {
    r.width = checkedParam(map, "reference/width", Range::closed(-1e3, 1e3));
    r.start = checkedParam(map, "reference/start", Range::closed(-1e9, 1e9), 0.0);
    const bool has_d = map.has("reference/duration"), has_l = map.has("reference/length");
    if (has_d && has_l) {
      throw ParamError("reference/length",
                       "parameters 'reference/duration' and 'reference/length' are both given; "
                       "give one of them");
    }
    if (has_l) {
      const double L = checkedParam(map, "reference/length", {0.0, 1e5, true, false});
      if (!std::isfinite(speed) || speed == 0.0) {
        throw ParamError("reference/length",
                         "parameter 'reference/length' needs a non-zero finite speed V to "
                         "convert it into a duration; got V = " +
                             std::to_string(speed));
      }
      r.duration = L / std::fabs(speed);
    } else {
      r.duration = checkedParam(map, "reference/duration", {0.0, 1e5, true, false});
    }
  }
  r.validate();
  return r;
}

ControlLaw::ControlLaw(const ControlSettings& s, double tau_max, double dt_min,
                       const ReferencePath& ref)
    : s_(s),
      ref_(ref),
      tau_max_(tau_max),
      buffer_(3, sim_core::DelayBuffer::capacityFor(tau_max, dt_min), s.interpolation) {
  validate(s_, tau_max_);
  ref_.validate();
}

void ControlLaw::setSettings(const ControlSettings& s) {
  validate(s, tau_max_);
  if (s.T_s != s_.T_s) have_sample_ = false;  // re-anchor the sampling grid
  s_ = s;
  buffer_.setInterpolation(s_.interpolation);
}

void ControlLaw::setReference(const ReferencePath& r) {
  r.validate();
  ref_ = r;
}

bool ControlLaw::addMeasurement(double t, const Measurement& m) {
  const double x[3] = {m.Y, m.psi1, m.psi2};
  double y[3] = {x[0], x[1], x[2]};
  if (have_filter_ && s_.T_f > 0.0 && std::isfinite(t) && t > t_filt_) {
    const double a = -std::expm1(-(t - t_filt_) / s_.T_f);  // 1 - exp(-dt / T_f), exact
    for (int j = 0; j < 3; ++j) y[j] = filt_[j] + a * (x[j] - filt_[j]);
  }
  if (!buffer_.push(t, y)) return false;  // non-finite or non-increasing: counted there
  for (int j = 0; j < 3; ++j) filt_[j] = y[j];
  t_filt_ = t;
  have_filter_ = true;
  return true;
}

ControlOutput ControlLaw::compute(double t) {
  ControlOutput out;
  // Sample-and-hold: evaluate the law on the grid t0 + k T_s, hold in between.
  bool evaluate = true;
  if (s_.T_s > 0.0 && have_sample_) {
    evaluate = t >= next_sample_ - 1e-9 * std::max(1.0, std::fabs(next_sample_));
  }
  if (evaluate) {
    double z[3];
    const sim_core::DelayBuffer::Status st = buffer_.query(t, s_.tau, z);
    held_status_ = st;
    if (st == sim_core::DelayBuffer::Status::kEmpty) {
      held_law_ = 0.0;
      held_ref_ = ref_.at(t - s_.tau);
      held_tau_ = 0.0;
    } else {
      const double t_used = st == sim_core::DelayBuffer::Status::kFallbackOldest
                                ? buffer_.oldestTime()
                            : st == sim_core::DelayBuffer::Status::kNewest ? buffer_.newestTime()
                                                                           : t - s_.tau;
      held_ref_ = ref_.at(t - s_.tau);
      held_law_ = -(s_.P_psi1 * z[1] + s_.P_psi2 * z[2] + s_.P_Y * (z[0] - held_ref_));
      held_tau_ = t - t_used;
      out.evaluated = true;
    }
    if (s_.T_s > 0.0) {
      if (!have_sample_) {
        next_sample_ = t + s_.T_s;
        have_sample_ = true;
      } else {
        const double k = std::floor((t - next_sample_) / s_.T_s) + 1.0;  // >= 1 sample period
        next_sample_ += std::max(1.0, k) * s_.T_s;
      }
    }
  }
  out.status = held_status_;
  out.delta_law = held_law_;
  out.y_ref = held_ref_;
  out.tau_effective = held_tau_;

  double target = s_.enable && std::isfinite(held_law_) ? held_law_ : 0.0;
  if (s_.steering_rate_limit > 0.0 && have_prev_) {
    const double dmax = s_.steering_rate_limit * std::max(0.0, t - t_prev_);
    if (target > delta_prev_ + dmax) {
      target = delta_prev_ + dmax;
      out.rate_limited = true;
    } else if (target < delta_prev_ - dmax) {
      target = delta_prev_ - dmax;
      out.rate_limited = true;
    }
  }
  if (target > s_.steering_limit) {
    target = s_.steering_limit;
    out.angle_limited = true;
  } else if (target < -s_.steering_limit) {
    target = -s_.steering_limit;
    out.angle_limited = true;
  }
  out.delta = target;
  delta_prev_ = target;
  t_prev_ = t;
  have_prev_ = true;
  return out;
}

void ControlLaw::reset() {
  buffer_.clear();
  have_filter_ = false;
  have_prev_ = false;
  have_sample_ = false;
  delta_prev_ = 0.0;
  held_law_ = held_ref_ = held_tau_ = 0.0;
  held_status_ = sim_core::DelayBuffer::Status::kEmpty;
}

const char* toString(sim_core::DelayBuffer::Status s) {
  switch (s) {
    case sim_core::DelayBuffer::Status::kOk:
      return "ok";
    case sim_core::DelayBuffer::Status::kFallbackOldest:
      return "fallback_oldest";
    case sim_core::DelayBuffer::Status::kNewest:
      return "newest";
    case sim_core::DelayBuffer::Status::kEmpty:
      return "empty";
  }
  return "unknown";
}

}  // namespace trailer_control
