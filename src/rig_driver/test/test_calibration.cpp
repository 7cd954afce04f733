// Raw -> SI conversions, servo calibration and zeroing. Expected values from the definitions
// (2 pi per revolution, counts per metre), worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "rig_driver/calibration.h"

using namespace rig_driver;
using sim_core::ParamError;
using sim_core::ParamMap;

TEST(Calibration, AngleWrapsAroundTheOffset) {
  const double cpr = 16384, k = 2 * M_PI / cpr;
  // Offset near the end of the range: readings just past the wrap are small positive angles.
  EXPECT_NEAR(angleFromRaw(10, 16380, 1, cpr), 14 * k, 1e-12);
  EXPECT_NEAR(angleFromRaw(16370, 16380, 1, cpr), -10 * k, 1e-12);
  EXPECT_NEAR(angleFromRaw(16370, 16380, -1, cpr), 10 * k, 1e-12);
  // Half a turn maps to +pi (the interval is (-pi, pi]).
  EXPECT_NEAR(angleFromRaw(8192, 0, 1, cpr), M_PI, 1e-12);
  EXPECT_NEAR(angleFromRaw(4096, 0, 1, cpr), M_PI / 2, 1e-12);
  EXPECT_NEAR(angleFromRaw(12288, 0, 1, cpr), -M_PI / 2, 1e-12);
}

TEST(Calibration, LinearEncoderAndBelt) {
  RigCalibration c;
  c.counts_per_metre = 100000;
  c.y_offset = 5000;
  EXPECT_DOUBLE_EQ(yFromCounts(5000, c), 0.0);
  EXPECT_DOUBLE_EQ(yFromCounts(6000, c), 0.01);
  c.y_sign = -1;
  EXPECT_DOUBLE_EQ(yFromCounts(6000, c), -0.01);
  // Belt toward the car's front at 0.3 m/s: reversing, V = -0.3.
  EXPECT_DOUBLE_EQ(speedFromBelt(300000, c), -0.3);
}

TEST(Calibration, ServoPulseRoundTripAndClamp) {
  RigCalibration c;  // 1500 us centre, 800 us/rad, [1000, 2000] us
  EXPECT_EQ(pulseFromSteering(0.0, c), 15000);
  EXPECT_EQ(pulseFromSteering(0.25, c), 17000);  // 1500 + 200 us
  EXPECT_EQ(pulseFromSteering(-0.25, c), 13000);
  EXPECT_EQ(pulseFromSteering(1.0, c), 20000);  // clamped at 2000 us
  EXPECT_EQ(pulseFromSteering(-1.0, c), 10000);
  EXPECT_EQ(pulseFromSteering(NAN, c), 15000);
  EXPECT_EQ(pulseFromSteering(INFINITY, c), 15000);
  EXPECT_NEAR(steeringFromPulse(17000, c), 0.25, 1e-12);
  c.servo_sign = -1;
  EXPECT_EQ(pulseFromSteering(0.25, c), 13000);
  EXPECT_NEAR(steeringFromPulse(13000, c), 0.25, 1e-12);
}

TEST(Calibration, FromMapDefaultsAndErrorsNameTheKey) {
  ParamMap m;
  m.numbers["psi1_offset"] = 1234;
  const RigCalibration c = calibrationFromMap(m);
  EXPECT_EQ(c.psi1_offset, 1234);
  EXPECT_EQ(c.counts_per_metre, 100000);
  const auto expectKey = [](ParamMap m, const std::string& key) {
    try {
      calibrationFromMap(m);
      ADD_FAILURE() << "no error for " << key;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos);
    }
  };
  ParamMap bad;
  bad.numbers["psi2_sign"] = 0.5;
  expectKey(bad, "psi2_sign");
  bad = {};
  bad.numbers["counts_per_metre"] = NAN;
  expectKey(bad, "counts_per_metre");
  bad = {};
  bad.numbers["psi1_offset"] = 16384;  // outside [0, cpr)
  expectKey(bad, "psi1_offset");
  bad = {};
  bad.numbers["servo_center"] = 2500;  // outside the pulse range
  expectKey(bad, "servo_center");
  bad = {};
  bad.text["y_offset"] = "left";
  expectKey(bad, "y_offset");
}

TEST(ZeroCalibrator, CircularMeanAcrossTheWrap) {
  ZeroCalibrator z(16384);
  // Readings scattered around 0 = 16384: the arithmetic mean would be ~8192, the circular one 0.
  const int psi1[] = {16382, 16383, 0, 1, 2};
  const int psi2[] = {100, 101, 102, 103, 104};
  for (int i = 0; i < 5; ++i) z.add(psi1[i], psi2[i], 1000 + i);
  const auto r = z.result(5, 10.0);
  ASSERT_TRUE(r.ok) << r.message;
  const double d = std::min(r.psi1_offset, 16384 - r.psi1_offset);
  EXPECT_LT(d, 1e-6);
  EXPECT_NEAR(r.psi2_offset, 102.0, 1e-3);
  EXPECT_NEAR(r.y_offset, 1002.0, 1e-9);
  EXPECT_LT(r.psi1_spread, 3.0);
}

TEST(ZeroCalibrator, RefusesTooFewSamplesOrAMovingVehicle) {
  ZeroCalibrator z(16384);
  z.add(0, 0, 0);
  EXPECT_FALSE(z.result(10, 5.0).ok);
  for (int i = 0; i < 50; ++i) z.add(static_cast<std::uint16_t>(i * 40), 0, 0);  // swinging
  const auto r = z.result(10, 5.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("spread"), std::string::npos);
}

TEST(ZeroCalibrator, YamlCarriesTheOffsets) {
  ZeroCalibrator::Result r;
  r.ok = true;
  r.psi1_offset = 1234.5;
  r.psi2_offset = 16000.25;
  r.y_offset = -42;
  const std::string y = calibrationYaml(r, true, "test");
  EXPECT_NE(y.find("psi1_offset: 1234.5"), std::string::npos) << y;
  EXPECT_NE(y.find("psi2_offset: 16000.25"), std::string::npos) << y;
  EXPECT_NE(y.find("y_offset: -42"), std::string::npos) << y;
  EXPECT_EQ(calibrationYaml(r, false, "").find("y_offset"), std::string::npos);
}
