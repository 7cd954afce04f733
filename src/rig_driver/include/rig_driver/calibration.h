// Raw rig readings <-> SI units: linear encoder counts -> Y, rotary sensor counts -> psi1, psi2
// (with wrap-around), belt speed -> V, servo pulse <-> steering angle delta. And the zeroing of
// the angle sensors with the vehicle standing straight (circular mean of the raw readings).
#pragma once

#include <cstdint>
#include <string>

#include "sim_core/param_map.h"

namespace rig_driver {

struct RigCalibration {
  double counts_per_metre = 100000.0;     // linear encoder resolution [counts/m]
  double y_offset = 0.0;                  // encoder reading at Y = 0 [counts]
  double y_sign = 1.0;                    // +1 or -1: direction of the encoder vs. Y (left)
  double angle_counts_per_rev = 16384.0;  // rotary sensor resolution [counts/rev], <= 65536
  double psi1_offset = 0.0;               // psi1 sensor reading with the car straight [counts]
  double psi1_sign = 1.0;                 // +1 or -1
  double psi2_offset = 0.0;               // psi2 sensor reading with the trailer straight [counts]
  double psi2_sign = 1.0;                 // +1 or -1
  double belt_speed_sign = -1.0;          // V = belt_speed_sign * belt speed: -1 when the belt
                                          // moving toward the car's front means reversing
  double servo_center = 1500.0;           // servo pulse at delta = 0 [us]
  double servo_us_per_rad = 800.0;        // servo pulse per steering angle [us/rad], > 0
  double servo_sign = 1.0;                // +1: a longer pulse steers left
  double servo_min_pulse = 1000.0;        // smallest pulse the servo accepts [us]
  double servo_max_pulse = 2000.0;        // largest pulse the servo accepts [us]
};

// Keys (flat, in the node's private namespace): counts_per_metre, y_offset, y_sign,
// angle_counts_per_rev, psi1_offset, psi1_sign, psi2_offset, psi2_sign, belt_speed_sign,
// servo_center, servo_us_per_rad, servo_sign, servo_min_pulse, servo_max_pulse. Missing keys
// keep the defaults above. Throws sim_core::ParamError naming the key.
RigCalibration calibrationFromMap(const sim_core::ParamMap& map);
void validate(const RigCalibration& c);

// Throws ParamError unless v is +1 or -1.
void checkSign(const std::string& key, double v);

// Checks the sensor-mounting fields that the driver's calibration and the emulator's hardware
// truth (EmulatorConfig) share under the same names: encoder scale, offset (an int32 reading)
// and sign, rotary resolution, offsets and signs, servo scale and sign. Throws ParamError naming
// the key.
template <class Mounting>
void validateMounting(const Mounting& c) {
  using sim_core::checkValue;
  using sim_core::Range;
  checkValue("counts_per_metre", c.counts_per_metre, Range::positive());
  checkValue("y_offset", c.y_offset, Range::closed(-2147483648.0, 2147483647.0));
  checkSign("y_sign", c.y_sign);
  checkValue("angle_counts_per_rev", c.angle_counts_per_rev, Range{1.0, 65536.0, true, false});
  checkValue("psi1_offset", c.psi1_offset, Range{0.0, c.angle_counts_per_rev, false, true});
  checkSign("psi1_sign", c.psi1_sign);
  checkValue("psi2_offset", c.psi2_offset, Range{0.0, c.angle_counts_per_rev, false, true});
  checkSign("psi2_sign", c.psi2_sign);
  checkValue("servo_us_per_rad", c.servo_us_per_rad, Range::positive());
  checkSign("servo_sign", c.servo_sign);
}

// Angle [rad] in (-pi, pi] of a rotary reading: sign * wrap(raw - offset) * 2 pi / counts.
double angleFromRaw(double raw, double offset, double sign, double counts_per_rev);
double yFromCounts(std::int32_t counts, const RigCalibration& c);             // [m]
double speedFromBelt(std::int32_t belt_speed_um_s, const RigCalibration& c);  // V [m/s]
double psi1FromRaw(std::uint16_t raw, const RigCalibration& c);               // [rad]
double psi2FromRaw(std::uint16_t raw, const RigCalibration& c);               // [rad]

// Servo: pulse [0.1 us units on the wire] for a steering angle, clamped to the pulse range, and
// back. NaN maps to the centre pulse.
std::uint16_t pulseFromSteering(double delta, const RigCalibration& c);
double steeringFromPulse(std::uint16_t pulse, const RigCalibration& c);  // [rad]

// Zeroing of the angle sensors (and optionally the encoder) with the vehicle straight.
class ZeroCalibrator {
 public:
  explicit ZeroCalibrator(double angle_counts_per_rev) : cpr_(angle_counts_per_rev) {}
  void add(std::uint16_t psi1_raw, std::uint16_t psi2_raw, std::int32_t encoder_counts);
  std::size_t samples() const { return n_; }

  struct Result {
    bool ok = false;
    std::string message;       // why not ok
    double psi1_offset = 0.0;  // [counts] in [0, counts_per_rev)
    double psi2_offset = 0.0;  // [counts]
    double y_offset = 0.0;     // mean encoder reading [counts]
    double psi1_spread = 0.0;  // circular standard deviation [counts]
    double psi2_spread = 0.0;  // [counts]
  };
  // Fails when fewer than min_samples were added or a spread exceeds max_spread [counts]
  // (the vehicle was moving).
  Result result(std::size_t min_samples, double max_spread) const;

 private:
  double cpr_;
  std::size_t n_ = 0;
  double s1_ = 0, c1_ = 0, s2_ = 0, c2_ = 0, y_ = 0;
};

// YAML text with the offsets (keys psi1_offset, psi2_offset and, when with_y, y_offset),
// loadable with rosparam into the driver's private namespace.
std::string calibrationYaml(const ZeroCalibrator::Result& r, bool with_y,
                            const std::string& comment);

}  // namespace rig_driver
