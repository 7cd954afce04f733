#include "rig_driver/rig_emulator.h"

#include <algorithm>
#include <cmath>

#include "rig_driver/calibration.h"

namespace rig_driver {

using trailer_dynamics::checkedParam;
using trailer_dynamics::checkValue;
using trailer_dynamics::ParamError;
using trailer_dynamics::Range;
namespace td = trailer_dynamics;

namespace {
constexpr double kPi = 3.14159265358979323846;

td::SimulatorSettings simSettings(const EmulatorConfig& c) {
  td::SimulatorSettings s;
  s.V = c.V;
  s.dt = c.dt;
  s.steering_limit = c.steering_limit;
  s.jackknife_limit = c.jackknife_limit;
  return s;
}

double wrapCounts(double v, double cpr) {
  double r = std::fmod(v, cpr);
  if (r < 0.0) r += cpr;
  return r;
}
}  // namespace

void validate(const EmulatorConfig& c) {
  td::validate(c.vehicle);
  td::checkSpeed(c.V, "V");
  checkValue("dt", c.dt, Range{0.0, 0.01, true, false});
  if (c.measurement_every < 1 || c.measurement_every > 1000)
    throw ParamError("measurement_every",
                     "parameter 'measurement_every' = " + std::to_string(c.measurement_every) +
                         ": allowed [1, 1000]");
  checkValue("steering_limit", c.steering_limit, Range::open(0.0, kPi / 2));
  checkValue("jackknife_limit", c.jackknife_limit, Range{0.0, kPi, true, false});
  for (int i = 0; i < td::kStateSize; ++i)
    checkValue("initial", c.initial[i], Range::closed(-1e3, 1e3));
  validateMounting(c);
  checkValue("encoder_noise", c.encoder_noise, Range::closed(0.0, 1e6));
  checkValue("angle_noise", c.angle_noise, Range::closed(0.0, 1e4));
  checkValue("filter_tau", c.filter_tau, Range::closed(0.0, 1.0));
  checkValue("servo_center", c.servo_center, Range::closed(500.0, 2500.0));
  checkValue("servo_tau", c.servo_tau, Range::closed(0.0, 1.0));
  checkValue("servo_rate", c.servo_rate, Range::positive());
  checkValue("servo_deadband", c.servo_deadband, Range::closed(0.0, 0.1));
  checkValue("command_timeout", c.command_timeout, Range{0.0, 10.0, true, false});
  validate(c.measurement_faults);
  validate(c.command_faults);
}

EmulatorConfig emulatorConfigFromMap(const td::ParamMap& m) {
  EmulatorConfig c;
  const char* const* keys = td::carTrailerParamKeys();
  td::ParamMap vehicle = td::toParamMap(c.vehicle);
  for (int i = 0; keys[i] != nullptr; ++i) {
    if (m.has(keys[i]) || m.text.count(keys[i])) {
      vehicle.numbers.erase(keys[i]);
      if (m.has(keys[i])) vehicle.numbers[keys[i]] = m.numbers.at(keys[i]);
      if (m.text.count(keys[i])) vehicle.text[keys[i]] = m.text.at(keys[i]);
    }
  }
  c.vehicle = td::carTrailerParamsFromMap(vehicle);
  const Range any = Range::any();
  c.V = checkedParam(m, "V", any, c.V);
  c.dt = checkedParam(m, "dt", Range{0.0, 0.01, true, false}, c.dt);
  c.measurement_every = td::checkedInt(m, "measurement_every", 1, 1000, c.measurement_every);
  c.steering_limit = checkedParam(m, "steering_limit", any, c.steering_limit);
  c.jackknife_limit = checkedParam(m, "jackknife_limit", any, c.jackknife_limit);
  c.initial[td::kY] = checkedParam(m, "initial/Y", any, 0.0);
  c.initial[td::kPsi1] = checkedParam(m, "initial/psi1", any, 0.0);
  c.initial[td::kPsi2] = checkedParam(m, "initial/psi2", any, 0.0);
  c.initial[td::kSigma1] = checkedParam(m, "initial/sigma1", any, 0.0);
  c.initial[td::kSigma2] = checkedParam(m, "initial/sigma2", any, 0.0);
  c.initial[td::kSigma3] = checkedParam(m, "initial/sigma3", any, 0.0);
  c.counts_per_metre = checkedParam(m, "counts_per_metre", any, c.counts_per_metre);
  c.y_offset = checkedParam(m, "y_offset", any, c.y_offset);
  c.y_sign = checkedParam(m, "y_sign", any, c.y_sign);
  c.angle_counts_per_rev = checkedParam(m, "angle_counts_per_rev", any, c.angle_counts_per_rev);
  c.psi1_offset = checkedParam(m, "psi1_offset", any, c.psi1_offset);
  c.psi1_sign = checkedParam(m, "psi1_sign", any, c.psi1_sign);
  c.psi2_offset = checkedParam(m, "psi2_offset", any, c.psi2_offset);
  c.psi2_sign = checkedParam(m, "psi2_sign", any, c.psi2_sign);
  c.encoder_noise = checkedParam(m, "encoder_noise", any, c.encoder_noise);
  c.angle_noise = checkedParam(m, "angle_noise", any, c.angle_noise);
  c.filter_tau = checkedParam(m, "filter_tau", any, c.filter_tau);
  c.servo_center = checkedParam(m, "servo_center", any, c.servo_center);
  c.servo_us_per_rad = checkedParam(m, "servo_us_per_rad", any, c.servo_us_per_rad);
  c.servo_sign = checkedParam(m, "servo_sign", any, c.servo_sign);
  c.servo_tau = checkedParam(m, "servo_tau", any, c.servo_tau);
  c.servo_rate = checkedParam(m, "servo_rate", any, c.servo_rate);
  c.servo_deadband = checkedParam(m, "servo_deadband", any, c.servo_deadband);
  c.command_timeout = checkedParam(m, "command_timeout", any, c.command_timeout);
  c.measurement_faults = faultConfigFromMap(m, "fault/");
  c.command_faults = faultConfigFromMap(m, "command_fault/");
  const double seed = checkedParam(m, "seed", Range::closed(0.0, 9007199254740992.0), 1.0);
  c.seed = static_cast<std::uint64_t>(seed);
  validate(c);
  return c;
}

RigEmulator::RigEmulator(const EmulatorConfig& c)
    : c_(c),
      sim_(c.vehicle, simSettings(c)),
      meas_faults_(c.measurement_faults, c.seed * 2654435761u + 1),
      cmd_faults_(c.command_faults, c.seed * 2654435761u + 2),
      noise_rng_(c.seed) {
  validate(c_);
  reset(c_.initial);
}

void RigEmulator::reset(const td::State& x, double servo_position) {
  sim_.reset(x, sim_.time());
  servo_pos_ = servo_target_ = servo_position;
  // The controller's measurement filter keeps its state: it sees the jump like a real one would.
}

void RigEmulator::setLinkDrop(bool drop) {
  FaultConfig m = meas_faults_.config(), k = cmd_faults_.config();
  m.link_drop = k.link_drop = drop;
  meas_faults_.setConfig(m);
  cmd_faults_.setConfig(k);
}

std::uint16_t RigEmulator::status() const {
  std::uint16_t s = 0;
  if (hw_estop_ || pc_estop_) s |= kStatusEstop;
  if (servo_fault_) s |= kStatusServoFault;
  if (armed_ && !watchdog_) s |= kStatusArmed;
  if (watchdog_) s |= kStatusCmdWatchdog;
  return s;
}

void RigEmulator::onDatagram(double t, const std::uint8_t* d, std::size_t n) {
  cmd_faults_.push(t, d, n);
}

void RigEmulator::processCommand(double t, const std::uint8_t* d, std::size_t n) {
  CommandPacket p;
  if (decode(d, n, p) != DecodeStatus::kOk) {
    ++cmds_rejected_;
    return;
  }
  if (!SequenceTracker::isNewest(cmd_seq_.update(p.sequence))) return;
  ++cmds_accepted_;
  have_cmd_ = true;
  last_cmd_t_ = t;
  pc_estop_ = (p.flags & kFlagEstop) != 0;
  armed_ = (p.flags & kFlagArm) != 0 && !pc_estop_;
  cmd_pulse_ = p.servo_pulse;
  last_cmd_seq_ = p.sequence;
  last_cmd_heartbeat_ = p.heartbeat;
}

void RigEmulator::step() {
  const double t = sim_.time();
  std::uint8_t buf[FaultInjector::kMaxBytes];
  for (std::size_t n; (n = cmd_faults_.pop(t, buf)) != 0;) processCommand(t, buf, n);

  // Controller watchdog and arming decide the servo pulse.
  watchdog_ = !have_cmd_ || (t - last_cmd_t_) > c_.command_timeout;
  const std::uint16_t center = static_cast<std::uint16_t>(std::lround(c_.servo_center * 10.0));
  const bool apply = armed_ && !watchdog_ && !hw_estop_ && !pc_estop_ && !servo_fault_;
  applied_pulse_ = apply ? cmd_pulse_ : center;

  // Servo: first-order lag towards the target, rate limit, dead band, mechanical stop.
  servo_target_ =
      std::clamp(c_.servo_sign * (0.1 * applied_pulse_ - c_.servo_center) / c_.servo_us_per_rad,
                 -c_.steering_limit, c_.steering_limit);
  if (!servo_fault_) {
    const double err = servo_target_ - servo_pos_;
    if (std::abs(err) > c_.servo_deadband) {
      double rate = c_.servo_tau > 0.0 ? err / c_.servo_tau : err / c_.dt;
      rate = std::clamp(rate, -c_.servo_rate, c_.servo_rate);
      double move = rate * c_.dt;
      if (std::abs(move) > std::abs(err)) move = err;
      servo_pos_ += move;
    }
  }
  // Hold the model at its stop once jackknifed: the rig's hitch has a mechanical stop.
  if (!sim_.jackknifed())
    sim_.step(servo_pos_);
  else
    sim_.reset(sim_.state(), sim_.time() + c_.dt);

  sampleSensors();
  if (++steps_ % c_.measurement_every == 0) {
    MeasurementPacket p;
    p.status = status();
    p.sequence = ++meas_seq_;
    p.controller_time_us = static_cast<std::uint64_t>(std::llround(sim_.time() * 1e6));
    p.encoder_counts =
        static_cast<std::int32_t>(std::clamp(std::round(f_enc_), -2147483648.0, 2147483647.0));
    const double cpr = c_.angle_counts_per_rev;
    p.psi1_raw = static_cast<std::uint16_t>(wrapCounts(std::round(f_psi1_), cpr));
    p.psi2_raw = static_cast<std::uint16_t>(wrapCounts(std::round(f_psi2_), cpr));
    p.belt_speed_um_s = static_cast<std::int32_t>(std::lround(-c_.V * 1e6));
    p.servo_pulse = applied_pulse_;
    p.last_command_sequence = last_cmd_seq_;
    p.last_command_heartbeat = last_cmd_heartbeat_;
    std::uint8_t out[kMeasurementSize];
    encode(p, out);
    meas_faults_.push(sim_.time(), out, kMeasurementSize);
  }
}

void RigEmulator::sampleSensors() {
  const td::State& x = sim_.state();
  std::normal_distribution<double> n01(0.0, 1.0);
  const double k = c_.angle_counts_per_rev / (2.0 * kPi);
  // Sensors quantise (round) what they see plus noise; the controller filters the readings.
  const double enc = std::round(c_.y_offset + c_.y_sign * x[td::kY] * c_.counts_per_metre +
                                c_.encoder_noise * n01(noise_rng_));
  const double a1 = std::round(c_.psi1_offset + c_.psi1_sign * x[td::kPsi1] * k +
                               c_.angle_noise * n01(noise_rng_));
  const double a2 = std::round(c_.psi2_offset + c_.psi2_sign * x[td::kPsi2] * k +
                               c_.angle_noise * n01(noise_rng_));
  if (!filt_init_) {
    filt_init_ = true;
    f_enc_ = enc;
    f_psi1_ = a1;
    f_psi2_ = a2;
    return;
  }
  const double a = c_.filter_tau > 0.0 ? 1.0 - std::exp(-c_.dt / c_.filter_tau) : 1.0;
  f_enc_ += a * (enc - f_enc_);
  f_psi1_ += a * (a1 - f_psi1_);
  f_psi2_ += a * (a2 - f_psi2_);
}

std::size_t RigEmulator::popOutgoing(double t, std::uint8_t* out) {
  return meas_faults_.pop(t, out);
}

}  // namespace rig_driver
