// Delayed yaw-moment controller of paper 003, eq. (7), with the gains scaled by I_z (eq. 19):
//   M_z(t) = I_z (k_v (v(t - tau) - v0) - k_r (r(t - tau) - r0)).
// The delay is the shared time-true sim_core::DelayBuffer of the measured (v, r); before
// tau of history exists, the oldest sample is used (a constant initial history, as in the DDE).
// Time is passed in; no ROS.
#pragma once

#include <string>

#include "sim_core/delay_buffer.h"
#include "sim_core/param_map.h"

namespace vsc_delay {

struct ControllerSettings {
  bool enable = true;
  double kv = 0.0;                // k_v = K_v / I_z [rad/(m s)]
  double kr = 0.0;                // k_r = K_r / I_z [1/s]
  double tau = 0.0;               // feedback delay [s], 0 <= tau <= tau_max
  bool auto_equilibrium = true;   // (v0, r0) from the vehicle model for the current (delta, u)
  double v0 = 0.0, r0 = 0.0;      // manual desired state [m/s], [rad/s]
  double yaw_moment_limit = 1e5;  // |M_z| clamp [N m]

  // Keys: k_v, k_r, tau, enable, equilibrium_auto, v0, r0, yaw_moment_limit (all optional,
  // defaults above). Throws ParamError naming the key.
  static ControllerSettings fromParams(const sim_core::ParamMap& map, double tau_max);
  // Throws ParamError naming the field when a value is not finite or out of range.
  void validate(double tau_max) const;
};

class YawMomentController {
 public:
  // I_z [kg m^2] > 0; the buffer holds tau_max [s] at samples at least dt_min [s] apart.
  YawMomentController(double I_z, double tau_max, double dt_min);

  void setSettings(const ControllerSettings& s);  // validated (throws ParamError)
  const ControllerSettings& settings() const { return s_; }
  void setEquilibrium(double v0, double r0) { v0_ = v0, r0_ = r0; }  // used when auto
  double v0() const { return s_.auto_equilibrium ? v0_ : s_.v0; }
  double r0() const { return s_.auto_equilibrium ? r0_ : s_.r0; }

  // Measured state at t [s]. Rejects non-finite values and non-increasing stamps (false).
  bool push(double t, double v, double r);

  struct Output {
    double Mz = 0.0;  // [N m]
    bool limited = false;
    sim_core::DelayBuffer::Status status = sim_core::DelayBuffer::Status::kEmpty;
  };
  // The command at time t; zero when disabled or without any sample.
  Output compute(double t) const;

  void reset() { buf_.clear(); }
  const sim_core::DelayBuffer& buffer() const { return buf_; }

 private:
  double I_z_, tau_max_;
  ControllerSettings s_;
  double v0_ = 0.0, r0_ = 0.0;
  sim_core::DelayBuffer buf_;
};

}  // namespace vsc_delay
