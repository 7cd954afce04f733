#include "rig_driver/rig_driver_core.h"

#include <algorithm>
#include <cmath>

namespace rig_driver {

using sim_core::checkedParam;
using sim_core::Range;

DriverConfig driverConfigFromMap(const sim_core::ParamMap& m) {
  DriverConfig c;
  c.calibration = calibrationFromMap(m);
  c.limits = limitsFromMap(m);
  c.safety = safetyFromMap(m);
  c.estimator_tau = checkedParam(m, "estimator_tau", Range::closed(0.0, 1.0), c.estimator_tau);
  c.jackknife_limit = checkedParam(m, "jackknife_limit", Range{0.0, 3.141592653589793, true, false},
                                   c.jackknife_limit);
  const std::string key_file = sim_core::textParam(m, "key_file", "");
  const bool allow_v1 = checkedParam(m, "allow_unauthenticated", Range::closed(0, 1), 0.0) != 0.0;
  try {
    c.link = rig_rt::linkConfigFrom(key_file, allow_v1);
  } catch (const rig_rt::KeyError& e) {
    throw sim_core::ParamError("key_file", std::string("parameter 'key_file': ") + e.what());
  }
  return c;
}

void LatencyWindow::add(double v) {
  v_[head_] = v;
  head_ = (head_ + 1) % kSize;
  if (n_ < kSize) ++n_;
}

double LatencyWindow::quantile(double q) const {
  if (n_ == 0) return -1.0;
  std::copy(v_.begin(), v_.begin() + n_, scratch_.begin());
  const std::size_t k =
      std::min(n_ - 1, static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (n_ - 1) + 0.5));
  std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.begin() + n_);
  return scratch_[k];
}

double LatencyWindow::max() const {
  if (n_ == 0) return -1.0;
  return *std::max_element(v_.begin(), v_.begin() + n_);
}

RigDriverCore::RigDriverCore(const DriverConfig& c)
    : c_(c),
      link_(c.link, rig_rt::LinkEndpoint::Receives::kMeasurements),
      safety_(c.safety),
      limiter_(c.limits),
      est_(c.estimator_tau) {
  validate(c_.calibration);
  validate(c_.limits);
  validate(c_.safety);
}

RigDriverCore::Input RigDriverCore::onDatagram(double t, const std::uint8_t* d, std::size_t n,
                                               RigSample* out) {
  ++stats_.datagrams;
  MeasurementPacket p;
  switch (link_.receive(d, n, p)) {
    case rig_rt::LinkEndpoint::Verdict::kAccepted:
      break;
    case rig_rt::LinkEndpoint::Verdict::kNotNewest:
      return Input::kNotNewest;
    case rig_rt::LinkEndpoint::Verdict::kRejected:
      return Input::kRejected;
  }
  safety_.onMeasurement(t, p.status);

  const RigCalibration& cal = c_.calibration;
  RigSample s;
  s.raw = p;
  s.t_ctrl = 1e-6 * static_cast<double>(p.controller_time_us);
  s.Y = yFromCounts(p.encoder_counts, cal);
  s.psi1 = psi1FromRaw(p.psi1_raw, cal);
  s.psi2 = psi2FromRaw(p.psi2_raw, cal);
  s.V = speedFromBelt(p.belt_speed_um_s, cal);
  s.delta = steeringFromPulse(p.servo_pulse, cal);
  s.est = est_.update(s.t_ctrl, s.Y, s.psi1, s.psi2, s.V);
  if (std::abs(s.psi2) > c_.jackknife_limit) jackknifed_ = true;
  s.jackknifed = jackknifed_;
  // Round trip: the rig echoes the heartbeat (our send time [us]) of the newest command it took.
  if (p.last_command_heartbeat != 0 && p.last_command_heartbeat != last_echo_) {
    last_echo_ = p.last_command_heartbeat;
    const double rtt = t - 1e-6 * static_cast<double>(p.last_command_heartbeat);
    if (rtt >= 0.0 && rtt < 10.0) {
      s.latency = rtt;
      stats_.latency_last = rtt;
      lat_.add(rtt);
    }
  }
  if (out) *out = s;
  return Input::kMeasurement;
}

bool RigDriverCore::onSteering(double t, double delta) { return safety_.onCommand(t, delta); }

bool RigDriverCore::arm(double t, std::string* reason) {
  const bool was = safety_.armed();
  const bool ok = safety_.arm(t, reason);
  if (ok && !was) limiter_.reset(t);  // ramp from neutral
  return ok;
}

namespace {
std::uint64_t toMicros(double t) {
  return t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e6)) : 1u;
}
}  // namespace

SafetySupervisor::Output RigDriverCore::makeCommand(double t, std::uint8_t* out) {
  const SafetySupervisor::Output o = safety_.update(t);
  CommandPacket c;
  if (o.armed) {
    c.flags = kFlagArm;
    c.servo_pulse = pulseFromSteering(limiter_.update(t, o.steering), c_.calibration);
  } else {
    limiter_.reset(t);
    c.servo_pulse = pulseFromSteering(0.0, c_.calibration);
  }
  if (o.estop) c.flags = kFlagEstop;
  c.heartbeat = toMicros(t);
  link_.seal(c, out);
  ++stats_.commands_sent;
  return o;
}

void RigDriverCore::makeNeutralDisarm(double t, std::uint8_t* out) {
  safety_.disarm("shutdown");
  limiter_.reset(t);
  CommandPacket c;
  c.flags = safety_.estopLatched() ? kFlagEstop : 0;
  c.servo_pulse = pulseFromSteering(0.0, c_.calibration);
  c.heartbeat = toMicros(t);
  link_.seal(c, out);
  ++stats_.commands_sent;
}

}  // namespace rig_driver
