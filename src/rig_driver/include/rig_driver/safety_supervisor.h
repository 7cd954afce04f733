// Arming, latching e-stop, command and link watchdogs of the rig driver. Time [s] is passed in
// (a monotonic clock in the node). Rules:
// - nothing but neutral reaches the rig before arm() succeeded;
// - arm() is refused while the e-stop is latched, the link is down or the rig reports e-stop or
//   a servo fault;
// - a command older than command_timeout gives neutral steering (stays armed);
// - no measurement for link_timeout: link down, disarmed (the caller reports ERROR);
// - estop() disarms and latches; only resetEstop() clears the latch (and leaves it disarmed);
// - non-finite commands are rejected and counted; the previous command keeps ageing.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "sim_core/param_map.h"

namespace rig_driver {

struct SafetyConfig {
  double command_timeout = 0.1;  // no fresh steering command for this long -> neutral [s]
  double link_timeout = 0.2;     // no measurement for this long -> link down, disarm [s]
};

// Keys command_timeout, link_timeout in (0, 10]. Throws ParamError.
SafetyConfig safetyFromMap(const sim_core::ParamMap& map);
void validate(const SafetyConfig& c);

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetyConfig& c) : c_(c) {}

  struct Output {
    bool armed = false;
    bool estop = false;  // latched e-stop
    bool link_up = false;
    bool command_fresh = false;
    double steering = 0.0;  // target before limiting [rad]; 0 unless armed and fresh
  };

  // Returns false with a reason when refused.
  bool arm(double t, std::string* reason = nullptr);
  void disarm(const std::string& reason);
  void estop(const std::string& reason);
  void resetEstop();

  // A measurement arrived at t with the rig's status bits.
  void onMeasurement(double t, std::uint16_t rig_status);
  // A steering command arrived at t. Returns false (and counts) for a non-finite value.
  bool onCommand(double t, double steering);

  // Applies the watchdogs at time t.
  Output update(double t);

  bool armed() const { return armed_; }
  bool estopLatched() const { return estop_; }
  bool linkUp() const { return link_up_; }
  double lastMeasurementTime() const { return last_meas_; }  // NaN before the first
  const std::string& lastDisarmReason() const { return disarm_reason_; }
  std::uint64_t rejectedCommands() const { return rejected_; }
  std::uint64_t staleEvents() const { return stale_events_; }
  std::uint64_t linkLossEvents() const { return link_losses_; }
  void setConfig(const SafetyConfig& c) { c_ = c; }
  const SafetyConfig& config() const { return c_; }

 private:
  SafetyConfig c_;
  bool armed_ = false, estop_ = false, link_up_ = false;
  bool have_meas_ = false, have_cmd_ = false, was_fresh_ = false;
  double last_meas_ = std::numeric_limits<double>::quiet_NaN();
  double last_cmd_t_ = 0.0, last_cmd_ = 0.0;
  std::uint16_t rig_status_ = 0;
  std::string disarm_reason_ = "not armed yet";
  std::uint64_t rejected_ = 0, stale_events_ = 0, link_losses_ = 0;
};

}  // namespace rig_driver
