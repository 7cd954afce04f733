#include "rig_driver/calibration.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace rig_driver {

using sim_core::checkedParam;
using sim_core::checkValue;
using sim_core::ParamError;
using sim_core::ParamMap;
using sim_core::Range;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void checkSign(const std::string& key, double v) {
  if (v != 1.0 && v != -1.0) {
    std::ostringstream s;
    s << "parameter '" << key << "' = " << v << ": must be +1 or -1";
    throw ParamError(key, s.str());
  }
}

void validate(const RigCalibration& c) {
  validateMounting(c);
  checkSign("belt_speed_sign", c.belt_speed_sign);
  checkValue("servo_min_pulse", c.servo_min_pulse, Range::closed(0.0, 6553.5));
  checkValue("servo_max_pulse", c.servo_max_pulse, Range{c.servo_min_pulse, 6553.5, true, false});
  checkValue("servo_center", c.servo_center, Range::closed(c.servo_min_pulse, c.servo_max_pulse));
}

RigCalibration calibrationFromMap(const ParamMap& m) {
  RigCalibration c;
  const Range any = Range::any();
  c.counts_per_metre = checkedParam(m, "counts_per_metre", Range::positive(), c.counts_per_metre);
  c.y_offset = checkedParam(m, "y_offset", any, c.y_offset);
  c.y_sign = checkedParam(m, "y_sign", any, c.y_sign);
  c.angle_counts_per_rev = checkedParam(m, "angle_counts_per_rev", Range{1.0, 65536.0, true, false},
                                        c.angle_counts_per_rev);
  c.psi1_offset = checkedParam(m, "psi1_offset", any, c.psi1_offset);
  c.psi1_sign = checkedParam(m, "psi1_sign", any, c.psi1_sign);
  c.psi2_offset = checkedParam(m, "psi2_offset", any, c.psi2_offset);
  c.psi2_sign = checkedParam(m, "psi2_sign", any, c.psi2_sign);
  c.belt_speed_sign = checkedParam(m, "belt_speed_sign", any, c.belt_speed_sign);
  c.servo_center = checkedParam(m, "servo_center", any, c.servo_center);
  c.servo_us_per_rad = checkedParam(m, "servo_us_per_rad", any, c.servo_us_per_rad);
  c.servo_sign = checkedParam(m, "servo_sign", any, c.servo_sign);
  c.servo_min_pulse = checkedParam(m, "servo_min_pulse", any, c.servo_min_pulse);
  c.servo_max_pulse = checkedParam(m, "servo_max_pulse", any, c.servo_max_pulse);
  validate(c);
  return c;
}

double angleFromRaw(double raw, double offset, double sign, double cpr) {
  double d = std::fmod(raw - offset, cpr);  // (-cpr, cpr)
  if (d > 0.5 * cpr) d -= cpr;
  if (d <= -0.5 * cpr) d += cpr;
  return sign * d * (2.0 * kPi / cpr);
}

double yFromCounts(std::int32_t counts, const RigCalibration& c) {
  return c.y_sign * (static_cast<double>(counts) - c.y_offset) / c.counts_per_metre;
}

double speedFromBelt(std::int32_t belt, const RigCalibration& c) {
  return c.belt_speed_sign * static_cast<double>(belt) * 1e-6;
}

double psi1FromRaw(std::uint16_t raw, const RigCalibration& c) {
  return angleFromRaw(raw, c.psi1_offset, c.psi1_sign, c.angle_counts_per_rev);
}

double psi2FromRaw(std::uint16_t raw, const RigCalibration& c) {
  return angleFromRaw(raw, c.psi2_offset, c.psi2_sign, c.angle_counts_per_rev);
}

std::uint16_t pulseFromSteering(double delta, const RigCalibration& c) {
  double us = c.servo_center;
  if (std::isfinite(delta)) us += c.servo_sign * c.servo_us_per_rad * delta;
  if (us < c.servo_min_pulse) us = c.servo_min_pulse;
  if (us > c.servo_max_pulse) us = c.servo_max_pulse;
  return static_cast<std::uint16_t>(std::lround(us * 10.0));
}

double steeringFromPulse(std::uint16_t pulse, const RigCalibration& c) {
  return c.servo_sign * (0.1 * pulse - c.servo_center) / c.servo_us_per_rad;
}

void ZeroCalibrator::add(std::uint16_t psi1_raw, std::uint16_t psi2_raw, std::int32_t enc) {
  const double k = 2.0 * kPi / cpr_;
  s1_ += std::sin(k * psi1_raw);
  c1_ += std::cos(k * psi1_raw);
  s2_ += std::sin(k * psi2_raw);
  c2_ += std::cos(k * psi2_raw);
  y_ += static_cast<double>(enc);
  ++n_;
}

ZeroCalibrator::Result ZeroCalibrator::result(std::size_t min_samples, double max_spread) const {
  Result r;
  if (n_ < min_samples || n_ == 0) {
    r.message = "only " + std::to_string(n_) + " samples, need " + std::to_string(min_samples);
    return r;
  }
  const double n = static_cast<double>(n_), k = cpr_ / (2.0 * kPi);
  const auto offset = [&](double s, double c) {
    double a = std::atan2(s / n, c / n) * k;
    if (a < 0.0) a += cpr_;
    if (a >= cpr_) a -= cpr_;
    return a;
  };
  // Circular standard deviation sqrt(-2 ln R), in counts.
  const auto spread = [&](double s, double c) {
    const double R = std::min(1.0, std::hypot(s / n, c / n));
    return R > 0.0 ? std::sqrt(-2.0 * std::log(R)) * k : cpr_;
  };
  r.psi1_offset = offset(s1_, c1_);
  r.psi2_offset = offset(s2_, c2_);
  r.y_offset = y_ / n;
  r.psi1_spread = spread(s1_, c1_);
  r.psi2_spread = spread(s2_, c2_);
  if (r.psi1_spread > max_spread || r.psi2_spread > max_spread) {
    std::ostringstream s;
    s << "angle readings spread too much (psi1 " << r.psi1_spread << ", psi2 " << r.psi2_spread
      << " counts, allowed " << max_spread << "): is the vehicle standing straight and still?";
    r.message = s.str();
    return r;
  }
  r.ok = true;
  return r;
}

std::string calibrationYaml(const ZeroCalibrator::Result& r, bool with_y,
                            const std::string& comment) {
  std::ostringstream s;
  s << std::setprecision(10);
  s << "# Rig sensor zero offsets written by rig_driver calibration";
  if (!comment.empty()) s << " (" << comment << ")";
  s << "\n# Load into the driver's private namespace after the rig's defaults.\n";
  s << "psi1_offset: " << r.psi1_offset << "  # psi1 sensor reading, car straight [counts]\n";
  s << "psi2_offset: " << r.psi2_offset << "  # psi2 sensor reading, trailer straight [counts]\n";
  if (with_y) s << "y_offset: " << r.y_offset << "  # encoder reading at Y = 0 [counts]\n";
  return s.str();
}

}  // namespace rig_driver
