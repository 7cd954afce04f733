// ClosedLoop (the lockstep loop without ROS) and the run metrics with their early-stop rules.
// Expected values come from elsewhere: ROS's time arithmetic done by hand on integers, a loop
// written out here in the order of the nodes, and the linear theory (rightmost root) for the
// decay rate and the stability verdict.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "trailer_control/closed_loop.h"
#include "trailer_control/run_metrics.h"
#include "trailer_control/trailer_stability.h"

namespace trailer_control {
namespace {

using trailer_model::State;

const std::string kVehicle = std::string(VEHICLE_CONFIG_DIR) + "/car_trailer_full.yaml";

LoopParamMaps maps(double PY, double P1, double P2, double tau = 0.0, double T_f = 0.0,
                   double T_s = 0.0, double psi2_0 = 0.01, double duration = 40.0) {
  LoopParamMaps m = loopParamMaps(kVehicle, "");
  m.plant.numbers["V"] = -1.0;
  m.plant.numbers["initial/psi2"] = psi2_0;
  m.plant.numbers["duration"] = duration;
  m.controller.numbers["P_Y"] = PY;
  m.controller.numbers["P_psi1"] = P1;
  m.controller.numbers["P_psi2"] = P2;
  m.controller.numbers["tau"] = tau;
  m.controller.numbers["T_f"] = T_f;
  m.controller.numbers["T_s"] = T_s;
  return m;
}

double maxRe(const ClosedLoopConfig& c) {
  const TrailerStability lin(c.plant.vehicle, c.plant.sim.V);
  const ControlSettings& s = c.controller.settings;
  return lin.maxRe({s.P_Y, s.P_psi1, s.P_psi2}, {s.tau, s.T_f, s.T_s});
}

// The run to the duration (early stop off).
RunMetrics fullRun(ClosedLoop& loop, double max_re) {
  EarlyStopOptions off;
  off.enabled = false;
  return runMetrics(loop, off, max_re);
}

TEST(RosStamp, RoundsToNanosecondsLikeRosTime) {
  // ros::Time(t): sec = floor(t), nsec = round((t - sec) 1e9) with carry; toSec = sec + 1e-9 nsec.
  EXPECT_EQ(rosStampSeconds(0.0), 0.0);
  EXPECT_EQ(rosStampSeconds(0.5), 0.5);
  EXPECT_EQ(rosStampSeconds(2.9999999996), 3.0);  // carry into the seconds
  EXPECT_EQ(rosStampSeconds(1.2345678904), 1.0 + 1e-9 * 234567890.0);
  for (long k : {1L, 3L, 7L, 999L, 1001L, 12345L, 39999L}) {
    const double t = static_cast<double>(k) * 1e-3;
    const std::int64_t ns = k * 1000000;  // exact: k ms
    EXPECT_EQ(rosStampSeconds(t),
              static_cast<double>(ns / 1000000000) + 1e-9 * static_cast<double>(ns % 1000000000))
        << k;
  }
}

TEST(ClosedLoop, StepOrderOfTheNodes) {
  // The same loop written out: the state at t_k is measured and answered before step k; the plant
  // holds the command for the step; publish_every = 2 with command_timeout < 2 dt leaves every
  // second step at zero steering.
  for (int every : {1, 2}) {
    LoopParamMaps m = maps(-0.6566, 6.182, 10.0, 0.1, 0.05, 0.02, 0.05, 3.0);
    m.plant.numbers["publish_every"] = every;
    m.plant.numbers["command_timeout"] = 0.0015;
    const ClosedLoopConfig c = closedLoopConfig(m);
    ClosedLoop loop(c);
    trailer_model::CarTrailerSimulator sim(c.plant.vehicle, c.plant.sim);
    sim.reset(c.plant.initial, 0.0);
    ControlLaw law(c.controller.settings, c.controller.tau_max, c.controller.min_state_period,
                   c.controller.reference);
    double cmd = 0.0, cmd_t = -1e300;
    long k = 0;
    while (!loop.finished()) {
      const double t = rosStampSeconds(k * c.plant.sim.dt);
      ASSERT_EQ(loop.time(), t);
      if (k % every == 0) {
        const State& x = sim.state();
        law.addMeasurement(
            t, {x[trailer_model::kY], x[trailer_model::kPsi1], x[trailer_model::kPsi2]});
        cmd = law.compute(t).delta;
        cmd_t = t;
      }
      if (t - cmd_t > 0.0015) cmd = 0.0;
      sim.step(cmd);
      loop.advance();
      ++k;
      for (int i = 0; i < trailer_model::kStateSize; ++i)
        ASSERT_EQ(loop.state()[i], sim.state()[i]) << "k " << k << " i " << i;
      ASSERT_EQ(loop.sample().delta, sim.appliedSteering());
    }
    EXPECT_EQ(k, 3000);  // t_k >= 3 s - 1e-12 first at k = 3000
  }
}

TEST(ClosedLoop, RefusesWhatTheNodesRefuse) {
  LoopParamMaps m = maps(-0.6566, 6.182, 10.0, 1.5);  // tau > tau_max = 1 s
  EXPECT_THROW(closedLoopConfig(m), sim_core::ParamError);
  m = maps(-0.6566, 6.182, 10.0);
  m.controller.text["mode"] = "timer";
  EXPECT_THROW(closedLoopConfig(m), sim_core::ParamError);
  m = maps(-0.6566, 6.182, 10.0);
  m.plant.numbers["V"] = 0.0;
  EXPECT_THROW(closedLoopConfig(m), sim_core::ParamError);
}

TEST(RunMetrics, DecayRateIsMinusTheRightmostRoot) {
  // Small perturbation, stable gains: the fitted decay rate equals -max_re of the linear loop
  // (without and with delay and filter).
  struct Case {
    double PY, P1, P2, tau, T_f;
  } cases[] = {{-0.6566, 6.182, 10.0, 0.0, 0.0}, {-0.5, 5.0, 10.0, 0.1, 0.05}};
  for (const Case& k : cases) {
    const ClosedLoopConfig c = closedLoopConfig(maps(k.PY, k.P1, k.P2, k.tau, k.T_f, 0.0, 1e-3));
    const double mre = maxRe(c);
    ASSERT_LT(mre, 0.0);
    ClosedLoop loop(c);
    EarlyStopOptions off;
    off.enabled = false;
    const RunMetrics r = runMetrics(loop, off, mre);
    EXPECT_EQ(r.verdict, "stable");
    EXPECT_EQ(r.stop_reason, StopReason::kDuration);
    EXPECT_NEAR(r.decay_rate, -mre, 0.02 * std::fabs(mre) + 2e-3) << k.PY << " " << k.tau;
  }
}

TEST(RunMetrics, SettledStopAgreesWithTheFullRun) {
  const ClosedLoopConfig c = closedLoopConfig(maps(-0.6566, 6.182, 10.0, 0.0, 0.0, 0.0, 0.05, 60));
  const double mre = maxRe(c);
  ClosedLoop loop(c);
  const RunMetrics early = runMetrics(loop, EarlyStopOptions(), mre);
  const RunMetrics full = fullRun(loop, mre);
  EXPECT_EQ(early.stop_reason, StopReason::kSettled);
  EXPECT_LT(early.t_end, 60.0);
  EXPECT_EQ(early.verdict, "stable");
  EXPECT_EQ(full.verdict, "stable");
  EXPECT_EQ(early.peak_psi2, full.peak_psi2);  // the peak is at the start
  // Settled by the fit (c2) means the deviation fell by confirm_fraction below its peak:
  // ln(1 / fraction) / rate after the peak at least (the peak is at t = 0 here).
  EXPECT_GT(early.t_end, std::log(1.0 / EarlyStopOptions().confirm_fraction) / (-mre) * 0.9);
  EXPECT_NEAR(early.decay_rate, -mre, 0.05 * -mre);
  // Without the fit route (c2) it is settle_fraction (c1), later.
  EarlyStopOptions c1_only;
  c1_only.confirm_fraction = 0.0;
  const RunMetrics slow = runMetrics(loop, c1_only, mre);
  EXPECT_EQ(slow.stop_reason, StopReason::kSettled);
  EXPECT_EQ(slow.verdict, "stable");
  EXPECT_GT(slow.t_end, std::log(1.0 / c1_only.settle_fraction) / (-mre) * 0.9);
  EXPECT_GT(slow.t_end, early.t_end);
  EXPECT_NEAR(slow.decay_rate, -mre, 0.05 * -mre);
  // Without the linear theory's word there is no settled stop.
  const RunMetrics blind = runMetrics(loop, EarlyStopOptions(), RunMetrics::kNone);
  EXPECT_EQ(blind.stop_reason, StopReason::kDuration);
  EXPECT_EQ(blind.verdict, "stable");
}

TEST(RunMetrics, SlowlyUnstableRunIsNotSettled) {
  // P_Y slightly beyond the static boundary P_Y = 0: one real root just right of zero, the
  // others decay fast. The deviation first shrinks, then grows slowly; it must not be taken
  // for stable.
  const ClosedLoopConfig c = closedLoopConfig(maps(0.02, 6.182, 10.0, 0.0, 0.0, 0.0, 0.05));
  const double mre = maxRe(c);
  ASSERT_GT(mre, 0.0);
  ASSERT_LT(mre, 0.05);
  ClosedLoop loop(c);
  const RunMetrics r = runMetrics(loop, EarlyStopOptions(), mre);
  EXPECT_NE(r.stop_reason, StopReason::kSettled);
  EXPECT_EQ(r.verdict, "unstable");
  EXPECT_LT(r.decay_rate, 0.0);
  EXPECT_NEAR(r.decay_rate, -mre, 0.3 * mre);
}

TEST(RunMetrics, SlowlyUnstableRunStopsAsGrowing) {
  // The point of SlowlyUnstableRunIsNotSettled, from psi2 = 0.01 rad: growth at max_re ~ 0.01
  // 1/s cannot leave the linear regime before 40 s, and the fit confirms the rate: stopped as
  // growing, with the verdict of the full run.
  const ClosedLoopConfig c = closedLoopConfig(maps(0.02, 6.182, 10.0, 0.0, 0.0, 0.0, 0.01));
  const double mre = maxRe(c);
  ASSERT_GT(mre, 0.0);
  ClosedLoop loop(c);
  const RunMetrics early = runMetrics(loop, EarlyStopOptions(), mre);
  const RunMetrics full = fullRun(loop, mre);
  EXPECT_EQ(early.stop_reason, StopReason::kGrowing);
  EXPECT_LT(early.t_end, 20.0);
  EXPECT_EQ(early.verdict, "unstable");
  EXPECT_EQ(full.verdict, "unstable");
  EXPECT_NEAR(early.decay_rate, -mre, 0.05 * mre);
  // Without the linear theory's word there is no growing stop.
  const RunMetrics blind = runMetrics(loop, EarlyStopOptions(), RunMetrics::kNone);
  EXPECT_EQ(blind.stop_reason, StopReason::kDuration);
}

TEST(RunMetrics, EarlyStopKeepsTheVerdictOfTheFullRun) {
  // Points of the README's benchmark map of several kinds: stable (settled, and too slow to
  // settle), unstable with saturation (duration), jackknife early, and a run whose jackknife
  // comes late (P_Y = -2, P_psi1 = 0: the growth rule before this stopped it as "unstable" at
  // ~32 s, the full run jackknifes at ~38 s).
  struct Case {
    double PY, P1;
  } cases[] = {{-0.6566, 6.182}, {0.2916, 2.5},   {-2.0, 5.0},  {-2.0, 0.0},
               {-2.0, 14.0},     {-1.6875, 12.5}, {-0.125, 5.0}};
  for (const Case& k : cases) {
    const ClosedLoopConfig c = closedLoopConfig(maps(k.PY, k.P1, 10.0));
    const double mre = maxRe(c);
    ClosedLoop loop(c);
    const RunMetrics early = runMetrics(loop, EarlyStopOptions(), mre);
    const RunMetrics full = fullRun(loop, mre);
    EXPECT_EQ(early.verdict, full.verdict)
        << k.PY << " " << k.P1 << " " << toString(early.stop_reason);
    EXPECT_LE(early.t_end, full.t_end);
  }
}

TEST(RunMetrics, JackknifeStopsTheRun) {
  const ClosedLoopConfig c = closedLoopConfig(maps(-0.6566, 6.182, -5.0, 0.0, 0.0, 0.0, 0.05));
  ClosedLoop loop(c);
  const RunMetrics r = runMetrics(loop, EarlyStopOptions(), maxRe(c));
  EXPECT_EQ(r.verdict, "jackknife");
  EXPECT_EQ(r.stop_reason, StopReason::kJackknife);
  ASSERT_TRUE(std::isfinite(r.jackknife_time));
  EXPECT_EQ(r.t_end, r.jackknife_time);
  EXPECT_GT(r.peak_psi2, c.plant.sim.jackknife_limit);
  EXPECT_LT(r.t_end, 40.0);
}

TEST(RunMetrics, LaneChange) {
  LoopParamMaps m = maps(-0.6566, 6.182, 10.0, 0.0, 0.0, 0.0, 0.0, 60.0);
  m.controller.text["reference/type"] = "lane_change";
  m.controller.numbers["reference/width"] = 3.5;
  m.controller.numbers["reference/start"] = 5.0;
  m.controller.numbers["reference/duration"] = 20.0;
  const ClosedLoopConfig c = closedLoopConfig(m);
  ClosedLoop loop(c);
  EarlyStopOptions off;
  off.enabled = false;
  const RunMetrics r = runMetrics(loop, off, maxRe(c));
  EXPECT_EQ(r.verdict, "stable");
  ASSERT_TRUE(std::isfinite(r.lane_error));
  EXPECT_LT(std::fabs(r.lane_error), 0.05);  // 35 s after the change
  EXPECT_GE(r.lane_overshoot, 0.0);
  EXPECT_LT(r.lane_overshoot, 3.5);
  // A straight run has no lane metrics.
  const ClosedLoopConfig s = closedLoopConfig(maps(-0.6566, 6.182, 10.0, 0, 0, 0, 0.01, 5));
  ClosedLoop ls(s);
  const RunMetrics rs = runMetrics(ls, off, maxRe(s));
  EXPECT_FALSE(std::isfinite(rs.lane_error));
  EXPECT_FALSE(std::isfinite(rs.lane_overshoot));
}

}  // namespace
}  // namespace trailer_control
