#include "rig_rt/simulated_rig.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "rig_rt/sim_control.h"
#include "sim_core/param_map.h"

namespace rig_rt {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

trailer_model::SimulatorSettings simSettings(const SimulatedRigConfig& c) {
  trailer_model::SimulatorSettings s;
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

void check(const std::string& key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) throw ConfigError(key, rangeMessage(key, std::to_string(v), lo, hi));
}

void checkSign(const std::string& key, double v) {
  if (v != 1.0 && v != -1.0)
    throw ConfigError(key,
                      "config key '" + key + "' = " + std::to_string(v) + ": allowed +1 or -1");
}
}  // namespace

void validate(const SimulatedRigConfig& c) {
  try {
    trailer_model::validate(c.vehicle);
    trailer_model::checkSpeed(c.V, "V");
  } catch (const sim_core::ParamError& e) {
    throw ConfigError(e.key(), e.what());
  }
  check("period", c.dt, 1e-5, 0.01);
  check("steering_limit", c.steering_limit, 1e-6, kPi / 2 - 1e-6);
  check("jackknife_limit", c.jackknife_limit, 1e-6, kPi);
  for (int i = 0; i < trailer_model::kStateSize; ++i) check("initial", c.initial[i], -1e3, 1e3);
  check("counts_per_metre", c.counts_per_metre, 1e-9, 1e12);
  check("y_offset", c.y_offset, -2147483648.0, 2147483647.0);
  checkSign("y_sign", c.y_sign);
  check("angle_counts_per_rev", c.angle_counts_per_rev, 2.0, 65536.0);
  check("psi1_offset", c.psi1_offset, 0.0, c.angle_counts_per_rev - 1e-9);
  checkSign("psi1_sign", c.psi1_sign);
  check("psi2_offset", c.psi2_offset, 0.0, c.angle_counts_per_rev - 1e-9);
  checkSign("psi2_sign", c.psi2_sign);
  check("encoder_noise", c.encoder_noise, 0.0, 1e6);
  check("angle_noise", c.angle_noise, 0.0, 1e4);
  check("servo_center", c.servo_center, 500.0, 2500.0);
  check("servo_us_per_rad", c.servo_us_per_rad, 1e-6, 1e6);
  checkSign("servo_sign", c.servo_sign);
  check("servo_tau", c.servo_tau, 0.0, 1.0);
  check("servo_rate", c.servo_rate, 1e-9, kInf);
  check("servo_deadband", c.servo_deadband, 0.0, 0.1);
  validate(c.measurement_faults);
  validate(c.command_faults);
}

SimulatedRigConfig simulatedRigConfigFrom(Config& m) {
  SimulatedRigConfig c;
  sim_core::ParamMap vehicle = trailer_model::toParamMap(c.vehicle);
  const char* const* keys = trailer_model::carTrailerParamKeys();
  for (int i = 0; keys[i] != nullptr; ++i)
    vehicle.numbers[keys[i]] = m.number(keys[i], vehicle.numbers[keys[i]], -kInf, kInf);
  try {
    c.vehicle = trailer_model::carTrailerParamsFromMap(vehicle);
  } catch (const sim_core::ParamError& e) {
    throw ConfigError(e.key(), e.what());
  }
  c.V = m.number("V", c.V, -10.0, 10.0);
  c.dt = m.number("period", c.dt, 1e-4, 0.01);
  c.steering_limit = m.number("steering_limit", c.steering_limit, 1e-6, kPi / 2 - 1e-6);
  c.jackknife_limit = m.number("jackknife_limit", c.jackknife_limit, 1e-6, kPi);
  const char* init[trailer_model::kStateSize] = {
      "initial/X",      "initial/Y",      "initial/psi1",  "initial/psi2",
      "initial/sigma1", "initial/sigma2", "initial/sigma3"};
  for (int i = 0; i < trailer_model::kStateSize; ++i)
    c.initial[i] = m.number(init[i], 0.0, -1e3, 1e3);
  c.counts_per_metre = m.number("counts_per_metre", c.counts_per_metre, 1e-9, 1e12);
  c.y_offset = m.number("y_offset", c.y_offset, -2147483648.0, 2147483647.0);
  c.y_sign = m.sign("y_sign", c.y_sign);
  c.angle_counts_per_rev = m.number("angle_counts_per_rev", c.angle_counts_per_rev, 2.0, 65536.0);
  c.psi1_offset = m.number("psi1_offset", c.psi1_offset, 0.0, c.angle_counts_per_rev - 1e-9);
  c.psi1_sign = m.sign("psi1_sign", c.psi1_sign);
  c.psi2_offset = m.number("psi2_offset", c.psi2_offset, 0.0, c.angle_counts_per_rev - 1e-9);
  c.psi2_sign = m.sign("psi2_sign", c.psi2_sign);
  c.encoder_noise = m.number("encoder_noise", c.encoder_noise, 0.0, 1e6);
  c.angle_noise = m.number("angle_noise", c.angle_noise, 0.0, 1e4);
  c.servo_center = m.number("servo_center", c.servo_center, 500.0, 2500.0);
  c.servo_us_per_rad = m.number("servo_us_per_rad", c.servo_us_per_rad, 1e-6, 1e6);
  c.servo_sign = m.sign("servo_sign", c.servo_sign);
  c.servo_tau = m.number("servo_tau", c.servo_tau, 0.0, 1.0);
  c.servo_rate = m.number("servo_rate", c.servo_rate, 1e-9, 1e6);
  c.servo_deadband = m.number("servo_deadband", c.servo_deadband, 0.0, 0.1);
  c.measurement_faults = faultConfigFrom(m, "fault/");
  c.command_faults = faultConfigFrom(m, "command_fault/");
  // [0, 2^53 - 1]: every seed a double (the config's number) holds exactly. Not a long: it has
  // 32 bits on the ARM cRIO's ABI, where 2^53 - 1 became -1 ("allowed [0, -1]").
  c.seed = static_cast<std::uint64_t>(m.integer("seed", 1, 0, (std::int64_t{1} << 53) - 1));
  c.control_socket = m.text("control_socket", "");
  validate(c);
  return c;
}

SimulatedRig::SimulatedRig(const SimulatedRigConfig& c)
    : c_(c),
      sim_(c.vehicle, simSettings(c)),
      meas_faults_(c.measurement_faults, c.seed * 2654435761u + 1),
      cmd_faults_(c.command_faults, c.seed * 2654435761u + 2),
      noise_rng_(c.seed) {
  validate(c_);
  reset(c_.initial);
  if (!c_.control_socket.empty()) control_ = new SimControlServer(c_.control_socket);
}

SimulatedRig::~SimulatedRig() { delete control_; }

void SimulatedRig::reset(const trailer_model::State& x, double servo_position) {
  sim_.reset(x, sim_.time());
  servo_pos_ = servo_target_ = std::clamp(servo_position, -c_.steering_limit, c_.steering_limit);
  sampleSensors();
  // The controller's measurement filter keeps its state: it sees the jump like a real one would.
}

void SimulatedRig::setFaults(const FaultConfig& m, const FaultConfig& k) {
  meas_faults_.setConfig(m);
  cmd_faults_.setConfig(k);
}

void SimulatedRig::setLinkDrop(bool drop) {
  FaultConfig m = meas_faults_.config(), k = cmd_faults_.config();
  m.link_drop = k.link_drop = drop;
  setFaults(m, k);
}

bool SimulatedRig::jackknifed() const {
  return trailer_model::isJackknifed(sim_.state(), c_.jackknife_limit);
}

bool SimulatedRig::read(double, HalReadings& out) {
  out = sample_;
  out.estop_pressed = hw_estop_;
  out.servo_fault = servo_fault_;
  return true;
}

void SimulatedRig::writeServoPulse(double t, std::uint16_t pulse) {
  servo_target_ = std::clamp(c_.servo_sign * (0.1 * pulse - c_.servo_center) / c_.servo_us_per_rad,
                             -c_.steering_limit, c_.steering_limit);
  // The rig's physics follow the wall clock, not the loop: after a tick that came late (an
  // overrun: the loop stays on its grid and skips the missed ticks) the model takes one step
  // per period that has passed, at most kMaxStepsPerTick now and the rest at the next ticks.
  // The first call takes one step. Owed are at most kMaxBehind (a stopped process).
  behind_ = std::min(kMaxBehind, behind_ + (started_ ? std::max(0.0, t - last_t_) : c_.dt));
  started_ = true;
  last_t_ = t;
  for (int n = 0; behind_ >= 0.5 * c_.dt && n < kMaxStepsPerTick; ++n) {
    step();
    behind_ -= c_.dt;
  }
  sampleSensors();
}

void SimulatedRig::step() {
  // Servo: first-order lag towards the target, rate limit, dead band, mechanical stop.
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
}

void SimulatedRig::sampleSensors() {
  const trailer_model::State& x = sim_.state();
  std::normal_distribution<double> n01(0.0, 1.0);
  const double k = c_.angle_counts_per_rev / (2.0 * kPi);
  const double cpr = c_.angle_counts_per_rev;
  // Sensors quantise (round) what they see plus noise; the rotary ones wrap at a revolution.
  const double enc =
      std::round(c_.y_offset + c_.y_sign * x[trailer_model::kY] * c_.counts_per_metre +
                 c_.encoder_noise * n01(noise_rng_));
  const double a1 = std::round(c_.psi1_offset + c_.psi1_sign * x[trailer_model::kPsi1] * k +
                               c_.angle_noise * n01(noise_rng_));
  const double a2 = std::round(c_.psi2_offset + c_.psi2_sign * x[trailer_model::kPsi2] * k +
                               c_.angle_noise * n01(noise_rng_));
  sample_.encoder_counts = static_cast<std::int32_t>(std::clamp(enc, -2147483648.0, 2147483647.0));
  sample_.psi1_raw = static_cast<std::uint16_t>(wrapCounts(a1, cpr));
  sample_.psi2_raw = static_cast<std::uint16_t>(wrapCounts(a2, cpr));
  sample_.belt_speed_um_s = static_cast<std::int32_t>(std::lround(-c_.V * 1e6));
}

std::string SimulatedRig::handleControl(const std::string& line) {
  const std::vector<std::string> w = splitWords(line);
  if (w.empty()) return "error empty message";
  const std::string& cmd = w[0];
  std::ostringstream o;
  o.precision(17);
  if (cmd == "hello") {
    o << "ok hello V " << c_.V << " jackknife_limit " << c_.jackknife_limit << " steering_limit "
      << c_.steering_limit;
    return o.str();
  }
  if (cmd == "link_drop" || cmd == "estop_button" || cmd == "servo_fault") {
    if (w.size() != 2 || (w[1] != "0" && w[1] != "1")) return "error " + cmd + " needs 0 or 1";
    const bool on = w[1] == "1";
    if (cmd == "link_drop") setLinkDrop(on);
    if (cmd == "estop_button") setHardwareEstop(on);
    if (cmd == "servo_fault") setServoFault(on);
    return "ok " + cmd;
  }
  if (cmd == "reset") {
    if (w.size() != 9) return "error reset needs X Y psi1 psi2 sigma1 sigma2 sigma3 delta";
    double v[8];
    for (int i = 0; i < 8; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(w[1 + i].c_str(), &end);
      if (end == w[1 + i].c_str() || *end != '\0' || !std::isfinite(v[i]) || std::abs(v[i]) > 1e3)
        return "error reset: '" + w[1 + i] + "' is not a finite number in [-1000, 1000]";
    }
    trailer_model::State x;
    for (int i = 0; i < trailer_model::kStateSize; ++i) x[i] = v[i];
    reset(x, v[7]);
    return "ok reset";
  }
  if (cmd == "faults") {
    FaultConfig m, k;
    std::string why;
    if (!parseFaults(w, m, k, &why)) return "error " + why;
    setFaults(m, k);
    return "ok faults";
  }
  return "error unknown command '" + cmd +
         "' (allowed: hello, reset, link_drop, estop_button, servo_fault, faults)";
}

void SimulatedRig::poll(double) {
  if (!control_) return;
  std::string msg;
  for (int i = 0; i < 16 && control_->receive(msg); ++i) {
    const std::string r = handleControl(msg);
    if (msg.compare(0, 5, "hello") == 0) control_->setTelemetryToLastSender();
    control_->reply(r);
  }
}

void SimulatedRig::afterTick(double, std::uint16_t status, bool armed, bool measurement) {
  status_ = status;
  armed_ = armed;
  if (!control_ || !measurement) return;  // telemetry at the measurement rate
  const trailer_model::State& x = sim_.state();
  char b[512];
  std::snprintf(b, sizeof b, "truth %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %d %d %u",
                sim_.time(), x[trailer_model::kX], x[trailer_model::kY], x[trailer_model::kPsi1],
                x[trailer_model::kPsi2], x[trailer_model::kSigma1], x[trailer_model::kSigma2],
                x[trailer_model::kSigma3], servo_pos_, servo_target_, armed ? 1 : 0,
                jackknifed() ? 1 : 0, static_cast<unsigned>(status));
  control_->telemetry(b);
}

}  // namespace rig_rt
