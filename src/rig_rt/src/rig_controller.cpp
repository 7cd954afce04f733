#include "rig_rt/rig_controller.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rig_rt {

namespace {
void check(const char* key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) throw ConfigError(key, rangeMessage(key, std::to_string(v), lo, hi));
}

std::uint16_t tenths(double us) { return static_cast<std::uint16_t>(std::lround(us * 10.0)); }

double wrapCounts(double v, double cpr) {
  double r = std::fmod(v, cpr);
  if (r < 0.0) r += cpr;
  return r;
}
}  // namespace

void validate(const RigControllerConfig& c) {
  check("period", c.period, 1e-4, 0.1);
  check("measurement_every", c.measurement_every, 1, 1000);
  check("command_timeout", c.command_timeout, 1e-3, 10.0);
  check("filter_tau", c.filter_tau, 0.0, 1.0);
  check("angle_counts_per_rev", c.angle_counts_per_rev, 2.0, 65536.0);
  check("servo_min_pulse", c.servo_min_pulse, 100.0, 6000.0);
  check("servo_max_pulse", c.servo_max_pulse, c.servo_min_pulse, 6000.0);
  check("servo_center", c.servo_center, c.servo_min_pulse, c.servo_max_pulse);
  check("servo_max_rate", c.servo_max_rate, 1.0, 1e7);
  try {
    validate(c.link);
  } catch (const KeyError& e) {
    throw ConfigError("key_file", std::string("config key 'key_file': ") + e.what());
  }
}

RigControllerConfig controllerConfigFrom(Config& m) {
  RigControllerConfig c;
  c.period = m.number("period", c.period, 1e-4, 0.1);
  c.measurement_every =
      static_cast<int>(m.integer("measurement_every", c.measurement_every, 1, 1000));
  c.command_timeout = m.number("command_timeout", c.command_timeout, 1e-3, 10.0);
  c.filter_tau = m.number("filter_tau", c.filter_tau, 0.0, 1.0);
  c.angle_counts_per_rev = m.number("angle_counts_per_rev", c.angle_counts_per_rev, 2.0, 65536.0);
  c.servo_min_pulse = m.number("servo_min_pulse", c.servo_min_pulse, 100.0, 6000.0);
  c.servo_max_pulse = m.number("servo_max_pulse", c.servo_max_pulse, c.servo_min_pulse, 6000.0);
  c.servo_center = m.number("servo_center", c.servo_center, c.servo_min_pulse, c.servo_max_pulse);
  c.servo_max_rate = m.number("servo_max_rate", c.servo_max_rate, 1.0, 1e7);
  const std::string key_file = m.text("key_file", "");
  const bool allow_v1 = m.flag("allow_unauthenticated", false);
  try {
    c.link = linkConfigFrom(key_file, allow_v1);
  } catch (const KeyError& e) {
    throw ConfigError("key_file", std::string("config key 'key_file': ") + e.what());
  }
  validate(c);
  return c;
}

RigController::RigController(const RigControllerConfig& c)
    : c_(c),
      center_(tenths(c.servo_center)),
      min_(tenths(c.servo_min_pulse)),
      max_(tenths(c.servo_max_pulse)),
      link_((validate(c), c.link), LinkEndpoint::Receives::kCommands) {
  out_ = c_.servo_center;
  out_pulse_ = center_;
}

RigController::Input RigController::onDatagram(double t, const std::uint8_t* d, std::size_t n) {
  if (!std::isfinite(t)) {
    ++stats_.not_finite_time;
    return Input::kRejected;
  }
  CommandPacket p;
  switch (link_.receive(d, n, p)) {
    case LinkEndpoint::Verdict::kAccepted:
      break;
    case LinkEndpoint::Verdict::kNotNewest:
      return Input::kNotNewest;
    case LinkEndpoint::Verdict::kRejected:
      return Input::kRejected;
  }
  have_cmd_ = true;
  last_cmd_t_ = t;
  pc_estop_ = (p.flags & kFlagEstop) != 0;
  const bool arm = (p.flags & kFlagArm) != 0;
  // Unknown flag bits are ignored; a command that neither arms nor stops is the PC's
  // acknowledgement that may clear a latched e-stop.
  clear_request_ = !arm && !pc_estop_;
  armed_ = arm && !pc_estop_ && !latched_;
  cmd_pulse_ = p.servo_pulse;
  if (p.servo_pulse < min_ || p.servo_pulse > max_) ++stats_.range_clamps;
  last_seq_ = p.sequence;
  last_heartbeat_ = p.heartbeat;
  return Input::kAccepted;
}

double RigController::filterAngle(double& f, std::uint16_t raw, double a) {
  const double cpr = c_.angle_counts_per_rev;
  // Unwrap: the reading is taken as the nearest point on the circle to the filtered value.
  double d = std::fmod(static_cast<double>(raw) - f, cpr);
  if (d > cpr / 2) d -= cpr;
  if (d <= -cpr / 2) d += cpr;
  f += a * d;
  if (std::abs(f) > 1e6 * cpr) f = wrapCounts(f, cpr);  // keep the magnitude bounded
  return wrapCounts(std::round(f), cpr);
}

RigController::Tick RigController::tick(double t, const HalReadings& in, bool ok,
                                        std::uint8_t* meas_out) {
  const double dt = have_tick_ ? std::clamp(t - last_tick_t_, 0.0, 1.0) : c_.period;
  have_tick_ = true;
  last_tick_t_ = t;

  // E-stop latch: set by the hardware input or the PC; cleared only by a disarmed command
  // after the input is released.
  if ((ok && in.estop_pressed) || pc_estop_) {
    if (!latched_) ++stats_.estop_latches;
    latched_ = true;
    armed_ = false;
  } else if (latched_ && clear_request_ && ok) {
    latched_ = false;
  }
  clear_request_ = false;

  // The watchdog trips exactly at command_timeout after the newest command's arrival.
  const bool fresh = have_cmd_ && (t - last_cmd_t_) < c_.command_timeout;
  if (fresh_ && !fresh) ++stats_.watchdog_trips;
  fresh_ = fresh;
  const bool servo_fault = !ok || in.servo_fault;
  applying_ = armed_ && fresh_ && !latched_ && !servo_fault;

  if (applying_) {
    const double target = std::clamp(0.1 * cmd_pulse_, c_.servo_min_pulse, c_.servo_max_pulse);
    const double step = c_.servo_max_rate * dt;
    const double move = std::clamp(target - out_, -step, step);
    if (move != target - out_) ++stats_.rate_clamps;
    out_ += move;
  } else {
    out_ = c_.servo_center;  // neutral at once
  }
  out_ = std::clamp(out_, c_.servo_min_pulse, c_.servo_max_pulse);
  out_pulse_ = std::clamp(tenths(out_), min_, max_);

  // Filter of the readings (kept through faults; a failed read repeats the last sample).
  if (ok) {
    const double a =
        !filt_init_ ? 1.0 : (c_.filter_tau > 0.0 ? 1.0 - std::exp(-dt / c_.filter_tau) : 1.0);
    if (!filt_init_) {
      f_enc_ = in.encoder_counts;
      f_psi1_ = in.psi1_raw;
      f_psi2_ = in.psi2_raw;
      filt_init_ = true;
    }
    f_enc_ += a * (static_cast<double>(in.encoder_counts) - f_enc_);
    last_psi1_ = static_cast<std::uint16_t>(filterAngle(f_psi1_, in.psi1_raw, a));
    last_psi2_ = static_cast<std::uint16_t>(filterAngle(f_psi2_, in.psi2_raw, a));
  }

  status_ = 0;
  if (latched_ || (ok && in.estop_pressed)) status_ |= kStatusEstop;
  if (servo_fault) status_ |= kStatusServoFault;
  if (applying_) status_ |= kStatusArmed;
  if (!fresh_) status_ |= kStatusCmdWatchdog;
  if (!ok || in.encoder_fault) status_ |= kStatusEncoderFault;
  if (!ok || in.angle_fault) status_ |= kStatusAngleFault;

  Tick out;
  out.servo_pulse = out_pulse_;
  if (++ticks_ % static_cast<std::uint64_t>(c_.measurement_every) == 0 && meas_out != nullptr) {
    MeasurementPacket p;
    p.status = status_;
    p.controller_time_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, t) * 1e6));
    p.encoder_counts =
        static_cast<std::int32_t>(std::clamp(std::round(f_enc_), -2147483648.0, 2147483647.0));
    p.psi1_raw = last_psi1_;
    p.psi2_raw = last_psi2_;
    p.belt_speed_um_s = in.belt_speed_um_s;
    p.servo_pulse = out_pulse_;
    p.last_command_sequence = last_seq_;
    p.last_command_heartbeat = last_heartbeat_;
    out.measurement_size = link_.seal(p, meas_out);
    ++stats_.measurements;
    out.measurement = true;
  }
  return out;
}

}  // namespace rig_rt
