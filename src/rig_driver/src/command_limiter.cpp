#include "rig_driver/command_limiter.h"

#include <algorithm>
#include <cmath>

namespace rig_driver {

using sim_core::checkedParam;
using sim_core::checkValue;
using sim_core::Range;

void validate(const CommandLimits& l) {
  checkValue("max_steering", l.max_steering, Range::open(0.0, 1.5707963267948966));
  checkValue("max_rate", l.max_rate, Range::positive());
}

CommandLimits limitsFromMap(const sim_core::ParamMap& m) {
  CommandLimits l;
  l.max_steering =
      checkedParam(m, "max_steering", Range::open(0.0, 1.5707963267948966), l.max_steering);
  l.max_rate = checkedParam(m, "max_rate", Range::positive(), l.max_rate);
  return l;
}

double CommandLimiter::update(double t, double target) {
  if (!std::isfinite(target)) target = 0.0;
  target = std::clamp(target, -l_.max_steering, l_.max_steering);
  if (!started_) {
    started_ = true;
    t_ = t;
  }
  const double dt = std::max(0.0, t - t_);
  t_ = std::max(t_, t);
  const double step = l_.max_rate * dt;
  out_ += std::clamp(target - out_, -step, step);
  // A limit lowered at run time applies at once.
  out_ = std::clamp(out_, -l_.max_steering, l_.max_steering);
  return out_;
}

void CommandLimiter::reset(double t) {
  out_ = 0.0;
  t_ = t;
  started_ = true;
}

}  // namespace rig_driver
