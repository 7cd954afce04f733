// Tests of the control law of eq. (15) with delay, filter, sample-and-hold and limits. Expected
// values are computed from the formulas (eq. 15 by hand, the exact step response of a
// first-order filter, the quintic lane change's symmetry and end conditions).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "trailer_control/control_law.h"

namespace trailer_control {
namespace {

using sim_core::ParamError;
using sim_core::ParamMap;

ControlSettings plain(double P_Y, double P_psi1, double P_psi2) {
  ControlSettings s;
  s.P_Y = P_Y;
  s.P_psi1 = P_psi1;
  s.P_psi2 = P_psi2;
  s.steering_limit = 1.2;
  return s;
}

TEST(ControlLaw, Equation15WithoutDelay) {
  ControlLaw law(plain(-0.6566, 6.182, 10.0), 1.0, 1e-3);
  ASSERT_TRUE(law.addMeasurement(0.0, {0.02, -0.01, 0.005}));
  const ControlOutput o = law.compute(0.0);
  EXPECT_TRUE(o.evaluated);
  EXPECT_EQ(o.status, sim_core::DelayBuffer::Status::kOk);
  const double expected = -(6.182 * -0.01 + 10.0 * 0.005 + -0.6566 * 0.02);
  EXPECT_NEAR(o.delta, expected, 1e-15);
  EXPECT_NEAR(o.delta_law, expected, 1e-15);
  EXPECT_DOUBLE_EQ(o.tau_effective, 0.0);
}

TEST(ControlLaw, SignConventions) {
  // Positive hitch angle with positive P_psi2 steers right (delta < 0); a positive Y error with
  // the paper's negative P_Y steers left.
  ControlLaw law(plain(-0.5, 0.0, 10.0), 1.0, 1e-3);
  law.addMeasurement(0.0, {0.0, 0.0, 0.01});
  EXPECT_LT(law.compute(0.0).delta, 0.0);
  ControlLaw law2(plain(-0.5, 0.0, 10.0), 1.0, 1e-3);
  law2.addMeasurement(0.0, {0.1, 0.0, 0.0});
  EXPECT_GT(law2.compute(0.0).delta, 0.0);
}

TEST(ControlLaw, DelayedMeasurements) {
  ControlSettings s = plain(-1.0, 2.0, 3.0);
  s.tau = 0.1;
  ControlLaw law(s, 0.5, 1e-3);
  const double dt = 1e-3;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * dt;
    // Ramps: Y = t, psi1 = -2t, psi2 = 0.5t.
    ASSERT_TRUE(law.addMeasurement(t, {t, -2.0 * t, 0.5 * t}));
    const ControlOutput o = law.compute(t);
    if (t < 0.1 - 1e-9) {
      EXPECT_EQ(o.status, sim_core::DelayBuffer::Status::kFallbackOldest) << t;
      EXPECT_NEAR(o.tau_effective, t, 1e-12);  // the oldest sample is the one at t = 0
      EXPECT_NEAR(o.delta, 0.0, 1e-15);
    } else {
      const double td = t - 0.1;
      EXPECT_EQ(o.status, sim_core::DelayBuffer::Status::kOk) << t;
      EXPECT_NEAR(o.delta_law, -(2.0 * -2.0 * td + 3.0 * 0.5 * td + -1.0 * td), 1e-12) << t;
      EXPECT_DOUBLE_EQ(o.delta, std::min(1.2, o.delta_law));
      EXPECT_NEAR(o.tau_effective, 0.1, 1e-12);
    }
  }
}

TEST(ControlLaw, TauChangedAtRunTimeAndLimitedByTauMax) {
  ControlSettings s = plain(0.0, 0.0, 1.0);
  ControlLaw law(s, 0.2, 1e-3);
  for (int i = 0; i <= 500; ++i) law.addMeasurement(i * 1e-3, {0.0, 0.0, i * 1e-3});
  EXPECT_NEAR(law.compute(0.5).delta, -0.5, 1e-12);
  s.tau = 0.15;
  law.setSettings(s);
  EXPECT_NEAR(law.compute(0.5).delta, -0.35, 1e-12);
  s.tau = 0.25;  // beyond tau_max: refused, old settings kept
  try {
    law.setSettings(s);
    FAIL() << "tau > tau_max accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "tau");
    EXPECT_NE(std::string(e.what()).find("tau_max"), std::string::npos) << e.what();
  }
  EXPECT_DOUBLE_EQ(law.settings().tau, 0.15);
}

TEST(ControlLaw, FilterMatchesExactStepResponse) {
  // Unit step of psi2 at t = 0 through y' = (x - y) / T_f from y(0) = 0: y = 1 - exp(-t / T_f).
  ControlSettings s = plain(0.0, 0.0, 1.0);
  s.T_f = 0.05;
  ControlLaw law2(s, 0.1, 1e-4);
  law2.addMeasurement(0.0, {0.0, 0.0, 0.0});
  double tt = 0.0;
  for (int k = 1; tt < 0.3; ++k) {
    tt += (k % 3 + 1) * 1e-3;  // 2, 3, 1, 2, ... ms
    ASSERT_TRUE(law2.addMeasurement(tt, {0.0, 0.0, 1.0}));
    const ControlOutput o = law2.compute(tt);
    // The exact discretisation takes the input as the new sample over each interval, so the
    // continuous step response y(tt) = 1 - exp(-tt / T_f) holds at every sample.
    EXPECT_NEAR(-o.delta, 1.0 - std::exp(-tt / s.T_f), 1e-12) << tt;
  }
}

TEST(ControlLaw, FilterOffPassesThrough) {
  ControlLaw law(plain(0.0, 0.0, 1.0), 0.1, 1e-3);
  law.addMeasurement(0.0, {0.0, 0.0, 0.0});
  law.addMeasurement(0.001, {0.0, 0.0, 1.0});
  EXPECT_DOUBLE_EQ(law.compute(0.001).delta, -1.0);
}

TEST(ControlLaw, SampleAndHold) {
  ControlSettings s = plain(0.0, 0.0, 1.0);
  s.T_s = 0.01;
  ControlLaw law(s, 0.1, 1e-4);
  int evaluations = 0;
  double held = 0.0, t_eval = 0.0;
  for (int i = 0; i <= 100; ++i) {  // 1 ms calls for 0.1 s
    const double t = i * 1e-3;
    law.addMeasurement(t, {0.0, 0.0, t});
    const ControlOutput o = law.compute(t);
    if (o.evaluated) {
      ++evaluations;
      held = o.delta;
      t_eval = t;
      EXPECT_NEAR(o.delta, -t, 1e-12);
      EXPECT_NEAR(std::remainder(t, 0.01), 0.0, 1e-9) << t;  // on the grid 0, 0.01, ...
    } else {
      EXPECT_DOUBLE_EQ(o.delta, held) << t;
      EXPECT_LT(t - t_eval, 0.01);
    }
  }
  EXPECT_EQ(evaluations, 11);
  // T_s = 0: every call evaluates.
  s.T_s = 0.0;
  law.setSettings(s);
  law.addMeasurement(0.1005, {0.0, 0.0, 0.1005});
  EXPECT_TRUE(law.compute(0.1005).evaluated);
}

TEST(ControlLaw, AngleAndRateLimits) {
  ControlSettings s = plain(0.0, 0.0, 10.0);
  s.steering_limit = 0.3;
  s.steering_rate_limit = 2.0;  // 2 rad/s -> 2 mrad per 1 ms
  ControlLaw law(s, 0.1, 1e-4);
  law.addMeasurement(0.0, {0.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(law.compute(0.0).delta, 0.0);
  double prev = 0.0;
  for (int i = 1; i <= 400; ++i) {
    const double t = i * 1e-3;
    law.addMeasurement(t, {0.0, 0.0, -1.0});  // law asks for +10 rad
    const ControlOutput o = law.compute(t);
    EXPECT_NEAR(o.delta_law, 10.0, 1e-12);
    EXPECT_LE(o.delta, 0.3);
    EXPECT_LE(o.delta - prev, 2.0 * 1e-3 + 1e-12);
    if (i < 150) {
      EXPECT_NEAR(o.delta, std::min(0.3, 2.0 * t), 1e-9) << t;
      EXPECT_TRUE(o.rate_limited);
    }
    prev = o.delta;
  }
  EXPECT_DOUBLE_EQ(prev, 0.3);
  // Without a rate limit, the angle limit alone.
  s.steering_rate_limit = 0.0;
  law.setSettings(s);
  law.addMeasurement(0.5, {0.0, 0.0, 1.0});
  const ControlOutput o = law.compute(0.5);
  EXPECT_DOUBLE_EQ(o.delta, -0.3);
  EXPECT_TRUE(o.angle_limited);
}

TEST(ControlLaw, DisableCommandsZero) {
  ControlSettings s = plain(0.0, 0.0, 10.0);
  ControlLaw law(s, 0.1, 1e-4);
  law.addMeasurement(0.0, {0.0, 0.0, 0.05});
  EXPECT_DOUBLE_EQ(law.compute(0.0).delta, -0.5);
  s.enable = false;
  law.setSettings(s);
  law.addMeasurement(0.001, {0.0, 0.0, 0.05});
  EXPECT_DOUBLE_EQ(law.compute(0.001).delta, 0.0);
}

TEST(ControlLaw, RejectsBadMeasurements) {
  ControlLaw law(plain(-1.0, 1.0, 1.0), 0.1, 1e-3);
  EXPECT_TRUE(law.addMeasurement(0.0, {0.1, 0.0, 0.0}));
  EXPECT_FALSE(law.addMeasurement(0.001, {std::nan(""), 0.0, 0.0}));
  EXPECT_FALSE(law.addMeasurement(0.001, {0.0, std::numeric_limits<double>::infinity(), 0.0}));
  EXPECT_FALSE(law.addMeasurement(0.0, {0.0, 0.0, 0.0}));  // not increasing
  EXPECT_EQ(law.buffer().rejectedNonFinite(), 2u);
  EXPECT_EQ(law.buffer().rejectedNonIncreasing(), 1u);
  EXPECT_NEAR(law.compute(0.001).delta, 0.1, 1e-15);  // still the good sample
}

TEST(ControlLaw, EmptyGivesZeroAndResetForgets) {
  ControlLaw law(plain(-1.0, 1.0, 1.0), 0.1, 1e-3);
  ControlOutput o = law.compute(0.0);
  EXPECT_EQ(o.status, sim_core::DelayBuffer::Status::kEmpty);
  EXPECT_FALSE(o.evaluated);
  EXPECT_DOUBLE_EQ(o.delta, 0.0);
  law.addMeasurement(1.0, {0.1, 0.0, 0.0});
  EXPECT_NEAR(law.compute(1.0).delta, 0.1, 1e-15);
  law.reset();
  EXPECT_EQ(law.buffer().size(), 0u);
  EXPECT_TRUE(law.addMeasurement(0.0, {0.0, 0.0, 0.0}));  // earlier time accepted after reset
}

TEST(ReferencePath, LaneChangeShape) {
  ReferencePath r;
  r.kind = ReferencePath::Kind::kLaneChange;
  r.Y0 = 0.5;
  r.width = 3.5;
  r.duration = 4.0;
  r.start = 2.0;
  EXPECT_DOUBLE_EQ(r.at(0.0), 0.5);
  EXPECT_DOUBLE_EQ(r.at(2.0), 0.5);
  EXPECT_DOUBLE_EQ(r.at(6.0), 4.0);
  EXPECT_DOUBLE_EQ(r.at(100.0), 4.0);
  EXPECT_DOUBLE_EQ(r.target(), 4.0);
  EXPECT_NEAR(r.at(4.0), 0.5 + 1.75, 1e-15);  // half way at half time (point symmetry)
  for (double f : {0.1, 0.3, 0.45}) {
    EXPECT_NEAR(r.at(2.0 + f * 4.0) - 0.5, 3.5 - (r.at(6.0 - f * 4.0) - 0.5), 1e-12) << f;
  }
  // Zero slope at both ends (and zero curvature: C2), largest slope 1.875 width / duration.
  const double h = 1e-4;
  EXPECT_NEAR((r.at(2.0 + h) - r.at(2.0)) / h, 0.0, 1e-6);
  EXPECT_NEAR((r.at(6.0) - r.at(6.0 - h)) / h, 0.0, 1e-6);
  EXPECT_NEAR((r.at(4.0 + h) - r.at(4.0 - h)) / (2 * h), 1.875 * 3.5 / 4.0, 1e-6);
  // Monotone: no overshoot in the reference itself.
  double prev = r.at(2.0);
  for (double t = 2.0; t <= 6.0; t += 0.01) {
    EXPECT_GE(r.at(t), prev - 1e-15);
    prev = r.at(t);
  }
  ReferencePath straight;
  EXPECT_DOUBLE_EQ(straight.at(3.0), 0.0);
}

TEST(ControlLaw, LaneChangeReferenceEntersThroughPY) {
  ControlSettings s = plain(-0.5, 0.0, 0.0);
  ReferencePath r;
  r.kind = ReferencePath::Kind::kLaneChange;
  r.width = 2.0;
  r.duration = 1.0;
  ControlLaw law(s, 0.1, 1e-3, r);
  law.addMeasurement(5.0, {0.0, 0.0, 0.0});
  EXPECT_NEAR(law.compute(5.0).delta, -(-0.5 * (0.0 - 2.0)), 1e-15);  // Y_ref ahead of Y
}

TEST(Settings, ValidationNamesKey) {
  auto key_of = [](ControlSettings s, double tau_max) -> std::string {
    try {
      validate(s, tau_max);
    } catch (const ParamError& e) {
      return e.key();
    }
    return "";
  };
  ControlSettings s;
  EXPECT_EQ(key_of(s, 1.0), "");
  s.P_Y = std::nan("");
  EXPECT_EQ(key_of(s, 1.0), "P_Y");
  s = ControlSettings();
  s.P_psi2 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(key_of(s, 1.0), "P_psi2");
  s = ControlSettings();
  s.tau = -0.1;
  EXPECT_EQ(key_of(s, 1.0), "tau");
  s = ControlSettings();
  s.T_f = -1.0;
  EXPECT_EQ(key_of(s, 1.0), "T_f");
  s = ControlSettings();
  s.T_s = 2.0;
  EXPECT_EQ(key_of(s, 1.0), "T_s");
  s = ControlSettings();
  s.steering_limit = 0.0;
  EXPECT_EQ(key_of(s, 1.0), "steering_limit");
  s = ControlSettings();
  s.steering_rate_limit = -1.0;
  EXPECT_EQ(key_of(s, 1.0), "steering_rate_limit");
  EXPECT_THROW(ControlLaw(ControlSettings(), -1.0, 1e-3), std::exception);
}

TEST(Settings, FromMap) {
  ParamMap m;
  m.numbers["P_Y"] = -0.3;
  m.numbers["tau"] = 0.05;
  m.numbers["enable"] = 0.0;
  m.text["interpolation"] = "zoh";
  const ControlSettings s = controlSettingsFromMap(m, 0.5);
  EXPECT_DOUBLE_EQ(s.P_Y, -0.3);
  EXPECT_DOUBLE_EQ(s.P_psi2, 10.0);  // default kept
  EXPECT_DOUBLE_EQ(s.tau, 0.05);
  EXPECT_FALSE(s.enable);
  EXPECT_EQ(s.interpolation, sim_core::DelayBuffer::Interpolation::kZeroOrderHold);
  m.numbers["tau"] = 0.6;
  EXPECT_THROW(controlSettingsFromMap(m, 0.5), ParamError);
  m.numbers["tau"] = 0.05;
  m.text["interpolation"] = "cubic";
  try {
    controlSettingsFromMap(m, 0.5);
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "interpolation");
  }
  m.text.erase("interpolation");
  // the dynamic_reconfigure enum as its server leaves it on the parameter server: 0 | 1
  m.numbers["interpolation"] = 1.0;
  EXPECT_EQ(controlSettingsFromMap(m, 0.5).interpolation,
            sim_core::DelayBuffer::Interpolation::kZeroOrderHold);
  m.numbers["interpolation"] = 0.0;
  EXPECT_EQ(controlSettingsFromMap(m, 0.5).interpolation,
            sim_core::DelayBuffer::Interpolation::kLinear);
  m.numbers["interpolation"] = 2.0;
  EXPECT_THROW(controlSettingsFromMap(m, 0.5), ParamError);
  m.numbers.erase("interpolation");
  m.text["P_psi1"] = "six";
  try {
    controlSettingsFromMap(m, 0.5);
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "P_psi1");
  }
}

TEST(Settings, ReferenceFromMap) {
  ParamMap m;
  EXPECT_EQ(referenceFromMap(m, -1.0).kind, ReferencePath::Kind::kStraight);
  m.text["reference/type"] = "lane_change";
  m.numbers["reference/width"] = 3.0;
  m.numbers["reference/length"] = 20.0;
  m.numbers["reference/start"] = 1.0;
  const ReferencePath r = referenceFromMap(m, -2.0);
  EXPECT_EQ(r.kind, ReferencePath::Kind::kLaneChange);
  EXPECT_DOUBLE_EQ(r.duration, 10.0);  // 20 m at 2 m/s reversing
  EXPECT_THROW(referenceFromMap(m, 0.0), ParamError);
  m.numbers["reference/duration"] = 5.0;
  EXPECT_THROW(referenceFromMap(m, -2.0), ParamError);  // both given
  m.numbers.erase("reference/length");
  EXPECT_DOUBLE_EQ(referenceFromMap(m, -2.0).duration, 5.0);
  m.numbers["reference/duration"] = 0.0;
  EXPECT_THROW(referenceFromMap(m, -2.0), ParamError);
  m.numbers["reference/duration"] = 5.0;
  m.text["reference/type"] = "slalom";
  try {
    referenceFromMap(m, -2.0);
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "reference/type");
  }
}

}  // namespace
}  // namespace trailer_control
