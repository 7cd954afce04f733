#include "vsc_delay/yaw_moment_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsc_delay {

using sim_core::checkedParam;
using sim_core::checkValue;
using sim_core::Range;

ControllerSettings ControllerSettings::fromParams(const sim_core::ParamMap& m, double tau_max) {
  ControllerSettings s;
  s.enable = checkedParam(m, "enable", Range::closed(0, 1), 1.0) != 0.0;
  s.kv = checkedParam(m, "k_v", Range::closed(-1e4, 1e4), 0.0);
  s.kr = checkedParam(m, "k_r", Range::closed(-1e4, 1e4), 0.0);
  s.tau = checkedParam(m, "tau", Range::closed(0.0, tau_max), 0.0);
  s.auto_equilibrium = checkedParam(m, "equilibrium_auto", Range::closed(0, 1), 1.0) != 0.0;
  s.v0 = checkedParam(m, "v0", Range::closed(-100, 100), 0.0);
  s.r0 = checkedParam(m, "r0", Range::closed(-10, 10), 0.0);
  s.yaw_moment_limit = checkedParam(m, "yaw_moment_limit", Range::positive(), 1e5);
  return s;
}

void ControllerSettings::validate(double tau_max) const {
  checkValue("k_v", kv, Range::closed(-1e4, 1e4));
  checkValue("k_r", kr, Range::closed(-1e4, 1e4));
  checkValue("tau", tau, Range::closed(0.0, tau_max));
  checkValue("v0", v0, Range::closed(-100, 100));
  checkValue("r0", r0, Range::closed(-10, 10));
  checkValue("yaw_moment_limit", yaw_moment_limit, Range::positive());
}

YawMomentController::YawMomentController(double I_z, double tau_max, double dt_min)
    : I_z_(I_z), tau_max_(tau_max), buf_(2, sim_core::DelayBuffer::capacityFor(tau_max, dt_min)) {
  if (!(I_z > 0.0) || !std::isfinite(I_z)) throw std::invalid_argument("I_z must be > 0");
}

void YawMomentController::setSettings(const ControllerSettings& s) {
  s.validate(tau_max_);
  s_ = s;
}

bool YawMomentController::push(double t, double v, double r) {
  const double x[2] = {v, r};
  return buf_.push(t, x);
}

YawMomentController::Output YawMomentController::compute(double t) const {
  Output o;
  if (buf_.size() == 0) return o;
  double x[2];
  o.status = buf_.query(t, s_.tau, x);
  if (!s_.enable || o.status == sim_core::DelayBuffer::Status::kEmpty) return o;
  const double m = I_z_ * (s_.kv * (x[0] - v0()) - s_.kr * (x[1] - r0()));  // (7), (19)
  o.Mz = std::clamp(m, -s_.yaw_moment_limit, s_.yaw_moment_limit);
  o.limited = o.Mz != m;
  if (!std::isfinite(o.Mz)) o.Mz = 0.0;
  return o;
}

}  // namespace vsc_delay
