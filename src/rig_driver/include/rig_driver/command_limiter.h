// Steering command limiting before the servo calibration: angle clamp and rate limit. Time is
// passed in. While disarmed the output is held at neutral (0), so arming starts from neutral
// and ramps at the rate limit.
#pragma once

#include "sim_core/param_map.h"

namespace rig_driver {

struct CommandLimits {
  double max_steering = 0.4;  // |delta| clamp [rad]
  double max_rate = 4.0;      // |d delta / dt| limit [rad/s]
};

// Keys max_steering (0, pi/2), max_rate (0, inf). Throws ParamError.
CommandLimits limitsFromMap(const sim_core::ParamMap& map);
void validate(const CommandLimits& l);

class CommandLimiter {
 public:
  explicit CommandLimiter(const CommandLimits& l) : l_(l) {}

  // Output for target delta [rad] at time t [s]. A non-finite target is treated as neutral.
  double update(double t, double target);
  // Holds at neutral until the next update (e.g. when disarmed).
  void reset(double t);
  void setLimits(const CommandLimits& l) { l_ = l; }
  const CommandLimits& limits() const { return l_; }
  double output() const { return out_; }

 private:
  CommandLimits l_;
  double out_ = 0.0;  // [rad]
  double t_ = 0.0;    // time of the last update [s]
  bool started_ = false;
};

}  // namespace rig_driver
