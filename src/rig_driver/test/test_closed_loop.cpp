// Driver core + the emulated rig (rig_rt: RigController on the simulated rig) in one process (no
// sockets), closed by eq. (15) with the rig gains at V = -0.3 m/s: the perturbed reversing motion
// converges, also with 5 % loss both ways; the same perturbation without arming jackknifes (so the
// test can fail).
#include <gtest/gtest.h>

#include <cmath>

#include "rig_driver/rig_driver_core.h"
#include "rig_rt/rig_runtime.h"
#include "rig_rt/simulated_rig.h"

using namespace rig_driver;

namespace {
constexpr double kPY = -10.0, kP1 = 8.0, kP2 = 10.0;  // config/rig_gains.yaml

struct Outcome {
  double final_abs_psi2_max = 0, final_abs_Y_max = 0, final_abs_psi1_max = 0;
  double peak_psi2 = 0;
  bool jackknifed = false;
  std::uint64_t lost = 0;
};

Outcome run(double loss, bool arm, double seconds) {
  rig_rt::SimulatedRigConfig ec;
  ec.initial[trailer_model::kPsi2] = 0.1;
  ec.initial[trailer_model::kY] = 0.02;
  ec.psi1_offset = 12000;
  ec.psi2_offset = 50;
  ec.y_offset = -3000;
  ec.measurement_faults.loss = loss;
  ec.command_faults.loss = loss;
  ec.seed = 11;
  rig_rt::SimulatedRig hal(ec);
  rig_rt::RigControllerConfig rc;
  rc.link.key = rig_rt::randomKey();  // protocol v2, as deployed
  rig_rt::RigRuntime emu(rc, hal);
  DriverConfig dc;
  dc.link = rc.link;
  dc.calibration.psi1_offset = 12000;
  dc.calibration.psi2_offset = 50;
  dc.calibration.y_offset = -3000;
  RigDriverCore drv(dc);
  Outcome r;
  std::uint8_t buf[FaultInjector::kMaxBytes], cmd[kMaxPacketSize];
  const int steps = static_cast<int>(seconds / ec.dt);
  bool armed_once = false;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 1) * ec.dt;
    emu.tick(t);
    for (std::size_t n; (n = emu.popOutgoing(t, buf)) != 0;) {
      RigSample s;
      if (drv.onDatagram(t, buf, n, &s) == RigDriverCore::Input::kMeasurement) {
        if (arm && !armed_once) armed_once = drv.arm(t);
        drv.onSteering(t, -(kP1 * s.psi1 + kP2 * s.psi2 + kPY * s.Y));  // eq. (15)
      }
      // Answered also before the sessions are open (the handshake's first round trip).
      drv.makeCommand(t, cmd);
      emu.onDatagram(t, cmd, drv.commandSize());
    }
    const trailer_model::State& x = hal.state();
    r.peak_psi2 = std::max(r.peak_psi2, std::abs(x[trailer_model::kPsi2]));
    if (t > seconds - 3.0) {
      r.final_abs_psi2_max = std::max(r.final_abs_psi2_max, std::abs(x[trailer_model::kPsi2]));
      r.final_abs_psi1_max = std::max(r.final_abs_psi1_max, std::abs(x[trailer_model::kPsi1]));
      r.final_abs_Y_max = std::max(r.final_abs_Y_max, std::abs(x[trailer_model::kY]));
    }
  }
  r.jackknifed = drv.jackknifed();
  r.lost = drv.sequence().lost();
  return r;
}
}  // namespace

TEST(ClosedLoop, ConvergesAtTreadmillSpeed) {
  const Outcome r = run(0.0, true, 20.0);
  EXPECT_FALSE(r.jackknifed);
  // Residual set by sensor noise, quantisation and the servo dead band (a few mrad, a few mm).
  EXPECT_LT(r.final_abs_psi2_max, 0.01);
  EXPECT_LT(r.final_abs_psi1_max, 0.01);
  EXPECT_LT(r.final_abs_Y_max, 0.005);
}

TEST(ClosedLoop, ConvergesWithFivePercentLoss) {
  const Outcome r = run(0.05, true, 20.0);
  EXPECT_GT(r.lost, 100u);  // the loss really happened (~5 % of 5000)
  EXPECT_FALSE(r.jackknifed);
  EXPECT_LT(r.final_abs_psi2_max, 0.01);
  EXPECT_LT(r.final_abs_Y_max, 0.005);
}

TEST(ClosedLoop, WithoutArmingItJackknifes) {
  const Outcome r = run(0.0, false, 20.0);
  EXPECT_GT(r.peak_psi2, 1.0);
}
