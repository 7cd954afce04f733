// The delayed controller (eq. 7 with eq. 19 scaling) and the plant model of the nodes, without ROS.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_core/param_file.h"
#include "vsc_delay/vsc_plant.h"
#include "vsc_delay/yaw_moment_controller.h"

using namespace vsc_delay;

TEST(Controller, Equation7WithDelayAndScaling) {
  const double Iz = 2400.0;
  YawMomentController c(Iz, 1.0, 1e-3);
  ControllerSettings s;
  s.kv = 0.3;
  s.kr = 2.0;
  s.tau = 0.1;
  s.auto_equilibrium = false;
  s.v0 = -0.5;
  s.r0 = 0.4;
  c.setSettings(s);
  // v(t) = t, r(t) = 2 t sampled every 1 ms
  for (int i = 0; i <= 1000; ++i) {
    const double t = 1e-3 * i;
    ASSERT_TRUE(c.push(t, t, 2 * t));
  }
  const auto o = c.compute(1.0);
  EXPECT_EQ(o.status, sim_core::DelayBuffer::Status::kOk);
  const double vd = 0.9, rd = 1.8;  // at t - tau
  EXPECT_NEAR(o.Mz, Iz * (0.3 * (vd + 0.5) - 2.0 * (rd - 0.4)), 1e-6);
  // disabled -> zero
  s.enable = false;
  c.setSettings(s);
  EXPECT_EQ(c.compute(1.0).Mz, 0.0);
}

TEST(Controller, HostileInput) {
  YawMomentController c(2400.0, 0.5, 1e-3);
  EXPECT_FALSE(c.push(0.0, NAN, 0.0));
  EXPECT_TRUE(c.push(0.0, 0.0, 0.0));
  EXPECT_FALSE(c.push(0.0, 0.0, 0.0));  // not increasing
  ControllerSettings s;
  s.tau = 0.6;  // > tau_max
  try {
    c.setSettings(s);
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "tau");
  }
  s.tau = 0.1;
  s.kv = NAN;
  EXPECT_THROW(c.setSettings(s), sim_core::ParamError);
  // saturation
  s.kv = 0.0;
  s.kr = 1e3;
  s.auto_equilibrium = false;
  s.yaw_moment_limit = 5000.0;
  c.setSettings(s);
  ASSERT_TRUE(c.push(0.1, 0.0, 1.0));
  const auto o = c.compute(0.2);
  EXPECT_EQ(o.Mz, -5000.0);
  EXPECT_TRUE(o.limited);
  // before tau of history: the oldest sample (constant initial history)
  YawMomentController d(2400.0, 0.5, 1e-3);
  d.setSettings(s);
  ASSERT_TRUE(d.push(0.0, 0.0, 1e-3));
  EXPECT_EQ(d.compute(0.01).status, sim_core::DelayBuffer::Status::kFallbackOldest);
}

TEST(Controller, ParamsNameTheKey) {
  sim_core::ParamMap m;
  m.numbers["k_v"] = 0.1;
  m.numbers["tau"] = 3.0;
  try {
    ControllerSettings::fromParams(m, 2.0);
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "tau");
  }
}

TEST(Plant, StaysAtTheEquilibriumAndTurnsAtR0) {
  const VscParams p = VscParams::fromParams(
      sim_core::loadParamFile(std::string(CONFIG_DIR) + "/vsc_understeer.yaml"));
  VscPlant plant(p, TyreKind::kPac2002);
  const Equilibrium e = desiredEquilibrium(plant.model(), 0.2, 15.0);
  plant.reset({e.v, e.r}, 0.0);
  for (int i = 0; i < 2000; ++i) plant.step(1e-3, 0.2, 15.0, 0.0);
  EXPECT_NEAR(plant.x()[0], e.v, 1e-9);
  EXPECT_NEAR(plant.x()[1], e.r, 1e-9);
  EXPECT_NEAR(plant.psi(), std::remainder(2.0 * e.r, 2 * M_PI), 1e-9);  // psi = r t
  // steady circle: a_y = u r
  EXPECT_NEAR(plant.lateralAcceleration(0.2, 15.0, 0.0), 15.0 * e.r, 1e-8);
  // radius of the path: |(X, Y)| after a full turn returns close to the start
  const double T = 2 * M_PI / e.r;
  VscPlant q(p, TyreKind::kPac2002);
  q.reset({e.v, e.r}, 0.0);
  const int n = static_cast<int>(std::round(T / 1e-3));
  for (int i = 0; i < n; ++i) q.step(T / n, 0.2, 15.0, 0.0);
  EXPECT_LT(std::hypot(q.X(), q.Y()), 1e-6 * 15.0 * T);
  // a positive yaw moment increases the yaw rate
  VscPlant w(p, TyreKind::kPac2002);
  w.reset({e.v, e.r}, 0.0);
  w.step(1e-3, 0.2, 15.0, 1000.0);
  EXPECT_GT(w.x()[1], e.r);
}

TEST(Plant, SettingsNameTheKey) {
  sim_core::ParamMap m;
  m.text["tyre_model"] = "magic";
  try {
    PlantSettings::fromParams(m);
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "tyre_model");
  }
  sim_core::ParamMap m2;
  m2.numbers["u"] = -3;
  try {
    PlantSettings::fromParams(m2);
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "u");
  }
}
