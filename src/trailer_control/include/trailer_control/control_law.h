// Steering feedback of paper 000, eq. (15), with the pieces of a real loop the paper leaves out:
//
//   delta(t) = -(P_psi1 psi1 + P_psi2 psi2 + P_Y (Y - Y_ref))(t - tau)
//
// evaluated on measurements that pass, in this order, through
//   1. an optional first-order (exponential) measurement filter with time constant T_f, as on
//      the rig: y' = (x - y) / T_f, discretised exactly for the actual sample spacing;
//   2. the time-true delay buffer (DelayBuffer), queried at t - tau (linear interpolation or
//      zero-order hold); Y_ref is evaluated at the same instant t - tau (doc/interfaces.md);
//   3. an optional sample-and-hold at the control period T_s (the law is re-evaluated on the
//      grid t0 + k T_s only, held in between);
//   4. the steering-rate limit and the steering-angle limit (an actuator's limits, in that order
//      so that the output never exceeds the angle limit).
// Nothing here reads a clock: every time is passed in [s]. No allocation after construction.
#pragma once

#include <cstddef>
#include <string>

#include "sim_core/delay_buffer.h"
#include "sim_core/param_map.h"

namespace trailer_control {

// Y_ref(t): straight line or a smooth lane change (minimum-jerk quintic, C2 continuous):
//   s = clamp((t - start) / duration, 0, 1),  Y_ref = Y0 + width (10 s^3 - 15 s^4 + 6 s^5).
// Its largest slope is 1.875 width / duration at s = 1/2.
struct ReferencePath {
  enum class Kind { kStraight, kLaneChange };
  Kind kind = Kind::kStraight;
  double Y0 = 0.0;        // lateral position of the starting lane [m]
  double width = 0.0;     // lateral offset of the target lane, + to the left [m]
  double duration = 1.0;  // duration of the lane change [s], > 0
  double start = 0.0;     // start time of the lane change [s] (controller time)

  double at(double t) const;                                                   // Y_ref(t) [m]
  double target() const { return kind == Kind::kStraight ? Y0 : Y0 + width; }  // [m]
  // Throws ParamError (keys reference/...) when a value is non-finite or duration <= 0.
  void validate() const;
};

// Run-time settings (dynamic_reconfigure); validated by validate() in one place.
struct ControlSettings {
  double P_Y = -0.6566;   // gain of the lateral position [rad/m] (Table 1, V = -1: paper's point)
  double P_psi1 = 6.182;  // gain of the car's yaw angle [-]
  double P_psi2 = 10.0;   // gain of the hitch angle [-]
  double tau = 0.0;       // feedback delay added in the controller [s], <= tau_max
  double T_f = 0.0;       // measurement filter time constant [s]; 0 = no filter
  double T_s = 0.0;       // sample-and-hold period [s]; 0 = evaluate on every call
  double steering_limit = 0.6;     // |delta| limit [rad]
  double steering_rate_limit = 0;  // |d delta / dt| limit [rad/s]; 0 = no rate limit
  bool enable = true;              // false: command zero steering (rate-limited)
  sim_core::DelayBuffer::Interpolation interpolation =
      sim_core::DelayBuffer::Interpolation::kLinear;
};

// Allowed ranges (the error names key, value and range).
struct ControlLimits {
  static sim_core::Range gain() { return sim_core::Range::closed(-1e3, 1e3); }
  static sim_core::Range tau(double tau_max) { return sim_core::Range::closed(0.0, tau_max); }
  static sim_core::Range filter() { return sim_core::Range::closed(0.0, 10.0); }
  static sim_core::Range period() { return sim_core::Range::closed(0.0, 1.0); }
  static sim_core::Range steeringLimit() {
    return {0.0, 1.2, true, false};  // (0, 1.2] [rad]
  }
  static sim_core::Range rateLimit() { return sim_core::Range::closed(0.0, 100.0); }
};

// Throws sim_core::ParamError naming the key (P_Y, P_psi1, P_psi2, tau, T_f, T_s,
// steering_limit, steering_rate_limit).
void validate(const ControlSettings& s, double tau_max);

// Fills settings from a ParamMap (keys as above, optional: missing keys keep `defaults`;
// `interpolation` is read from map.text: "linear" or "zoh"; `enable` as 0/1). Validates.
ControlSettings controlSettingsFromMap(const sim_core::ParamMap& map, double tau_max,
                                       const ControlSettings& defaults = ControlSettings());

// Reference from a ParamMap: reference/type ("straight" | "lane_change", in map.text; default
// straight), reference/Y0, reference/width, reference/start, and either reference/duration [s]
// or reference/length [m] (converted with |speed| [m/s], which must then be non-zero).
ReferencePath referenceFromMap(const sim_core::ParamMap& map, double speed);

// Measured signals fed back by eq. (15).
struct Measurement {
  double Y = 0.0;     // lateral position of C1 [m]
  double psi1 = 0.0;  // yaw angle of the car [rad]
  double psi2 = 0.0;  // hitch angle [rad]
};

struct ControlOutput {
  double delta = 0.0;          // command after limits [rad]
  double delta_law = 0.0;      // eq. (15) before the limits [rad]
  double y_ref = 0.0;          // Y_ref used [m]
  double tau_effective = 0.0;  // t minus the time of the (delayed) measurement used [s]
  sim_core::DelayBuffer::Status status = sim_core::DelayBuffer::Status::kEmpty;
  bool evaluated = false;  // false: held (sample-and-hold) or no measurement yet
  bool angle_limited = false;
  bool rate_limited = false;
};

class ControlLaw {
 public:
  // tau_max sizes the delay buffer for measurements at least dt_min apart [s]. Throws
  // std::invalid_argument / ParamError on bad sizes or settings.
  ControlLaw(const ControlSettings& s, double tau_max, double dt_min,
             const ReferencePath& ref = ReferencePath());

  // Validated (ParamError, nothing changed on error). Takes effect from the next call.
  void setSettings(const ControlSettings& s);
  void setReference(const ReferencePath& r);  // validated like setSettings

  // Filters and stores a measurement taken at t [s]. Returns false (and changes nothing) when a
  // value is non-finite or t does not increase; the buffer counts these.
  bool addMeasurement(double t, const Measurement& m);

  // The command at time t [s] (t >= the newest measurement time for a causal loop).
  ControlOutput compute(double t);

  // Forgets history, filter state, hold and the previous command (it restarts from 0).
  void reset();

  const ControlSettings& settings() const { return s_; }
  const ReferencePath& reference() const { return ref_; }
  const sim_core::DelayBuffer& buffer() const { return buffer_; }
  double tauMax() const { return tau_max_; }
  double lastCommand() const { return delta_prev_; }  // [rad]

 private:
  ControlSettings s_;
  ReferencePath ref_;
  double tau_max_;
  sim_core::DelayBuffer buffer_;
  double filt_[3] = {0.0, 0.0, 0.0};
  double t_filt_ = 0.0;
  bool have_filter_ = false;
  double delta_prev_ = 0.0, t_prev_ = 0.0;
  bool have_prev_ = false;
  double held_law_ = 0.0, held_ref_ = 0.0, held_tau_ = 0.0;
  sim_core::DelayBuffer::Status held_status_ = sim_core::DelayBuffer::Status::kEmpty;
  double next_sample_ = 0.0;
  bool have_sample_ = false;
};

const char* toString(sim_core::DelayBuffer::Status s);

}  // namespace trailer_control
