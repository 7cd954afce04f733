#include "rig_driver/safety_supervisor.h"

#include <cmath>
#include <limits>

#include "rig_driver/protocol.h"

namespace rig_driver {

using sim_core::checkedParam;
using sim_core::checkValue;
using sim_core::Range;

void validate(const SafetyConfig& c) {
  checkValue("command_timeout", c.command_timeout, Range{0.0, 10.0, true, false});
  checkValue("link_timeout", c.link_timeout, Range{0.0, 10.0, true, false});
}

SafetyConfig safetyFromMap(const sim_core::ParamMap& m) {
  SafetyConfig c;
  c.command_timeout =
      checkedParam(m, "command_timeout", Range{0.0, 10.0, true, false}, c.command_timeout);
  c.link_timeout = checkedParam(m, "link_timeout", Range{0.0, 10.0, true, false}, c.link_timeout);
  return c;
}

bool SafetySupervisor::arm(double t, std::string* reason) {
  update(t);
  const char* why = nullptr;
  if (estop_)
    why = "e-stop is latched (call reset_estop first)";
  else if (!link_up_)
    why = "no link to the rig (no measurement within link_timeout)";
  else if (rig_status_ & kStatusEstop)
    why = "the rig reports its e-stop";
  else if (rig_status_ & kStatusServoFault)
    why = "the rig reports a servo fault";
  if (why != nullptr) {
    if (reason) *reason = why;
    return false;
  }
  armed_ = true;
  if (reason) *reason = "armed";
  return true;
}

void SafetySupervisor::disarm(const std::string& reason) {
  if (armed_) disarm_reason_ = reason;
  armed_ = false;
}

void SafetySupervisor::estop(const std::string& reason) {
  disarm("e-stop: " + reason);
  estop_ = true;
}

void SafetySupervisor::resetEstop() { estop_ = false; }

void SafetySupervisor::onMeasurement(double t, std::uint16_t status) {
  if (!have_meas_ || t >= last_meas_) last_meas_ = t;
  have_meas_ = true;
  link_up_ = true;
  rig_status_ = status;
  if (status & kStatusEstop) disarm("the rig reports its e-stop");
  if (status & kStatusServoFault) disarm("the rig reports a servo fault");
}

bool SafetySupervisor::onCommand(double t, double steering) {
  if (!std::isfinite(steering) || !std::isfinite(t)) {
    ++rejected_;
    return false;
  }
  have_cmd_ = true;
  last_cmd_t_ = t;
  last_cmd_ = steering;
  return true;
}

SafetySupervisor::Output SafetySupervisor::update(double t) {
  if (link_up_ && (!have_meas_ || !(t - last_meas_ <= c_.link_timeout))) {
    link_up_ = false;
    ++link_losses_;
    disarm("link lost: no measurement for more than link_timeout");
  }
  Output o;
  o.armed = armed_;
  o.estop = estop_;
  o.link_up = link_up_;
  o.command_fresh = have_cmd_ && (t - last_cmd_t_) <= c_.command_timeout;
  if (armed_ && was_fresh_ && !o.command_fresh) ++stale_events_;
  was_fresh_ = o.command_fresh;
  o.steering = (armed_ && o.command_fresh) ? last_cmd_ : 0.0;
  return o;
}

}  // namespace rig_driver
