// rostest: the nodes' closed loop (sim time, lockstep) after a small perturbation decays at minus
// the real part of the rightmost characteristic root of the linearised DDE (shared engine), 5 %.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <trailer_msgs/VehicleState.h>
#include <trailer_msgs/YawMoment.h>

#include <cmath>
#include <mutex>
#include <vector>

#include "delay_stability/dde_roots.h"
#include "sim_core/param_file.h"
#include "sim_testing/ros_test_main.h"
#include "vsc_delay/delayed_simulation.h"
#include "vsc_delay/linear_analysis.h"
#include "vsc_delay/vsc_plant.h"

using namespace vsc_delay;

TEST(ClosedLoop, PerturbationDecaysAtTheRightmostRoot) {
  ros::NodeHandle pnh("~");
  std::string file;
  double delta, u, kv, kr, tau, t_p;
  ASSERT_TRUE(pnh.getParam("vehicle", file));
  ASSERT_TRUE(pnh.getParam("delta", delta));
  ASSERT_TRUE(pnh.getParam("u", u));
  ASSERT_TRUE(pnh.getParam("k_v", kv));
  ASSERT_TRUE(pnh.getParam("k_r", kr));
  ASSERT_TRUE(pnh.getParam("tau", tau));
  ASSERT_TRUE(pnh.getParam("perturb_time", t_p));
  const BicycleModel model(VscParams::fromParams(sim_core::loadParamFile(file)),
                           TyreKind::kPac2002);
  const Equilibrium e = desiredEquilibrium(model, delta, u);
  PlantMatrix M;
  M.A = e.J;
  const auto roots = delay_stability::rightmostRoots(rankOne(M, kv, kr, tau));
  ASSERT_TRUE(roots.converged);
  ASSERT_LT(roots.max_re, 0.0);

  ros::NodeHandle nh;
  std::mutex m;
  Trajectory tr;
  long commands = 0;
  auto sub = nh.subscribe<trailer_msgs::VehicleState>(
      "vsc/state", 10000, [&](const trailer_msgs::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> l(m);
        tr.t.push_back(s->header.stamp.toSec());
        tr.x.emplace_back(s->v, s->r);
      });
  auto cs = nh.subscribe<trailer_msgs::YawMoment>("vsc/yaw_moment", 10000,
                                                  [&](const trailer_msgs::YawMoment::ConstPtr&) {
                                                    std::lock_guard<std::mutex> l(m);
                                                    ++commands;
                                                  });
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const ros::WallTime start = ros::WallTime::now();
  for (;;) {
    {
      std::lock_guard<std::mutex> l(m);
      if (!tr.t.empty() && tr.t.back() >= t_p + 3.8) break;
    }
    ASSERT_LT((ros::WallTime::now() - start).toSec(), 50.0)
        << "the closed loop did not reach t = 4.3 s";
    ros::WallDuration(0.01).sleep();
  }
  std::lock_guard<std::mutex> l(m);
  EXPECT_GT(commands, 1000);
  // before the perturbation the loop sits at the equilibrium the test computed independently
  for (std::size_t i = 0; i < tr.t.size() && tr.t[i] < t_p - 0.01; ++i) {
    EXPECT_NEAR(tr.x[i][0], e.v, 1e-6);
    EXPECT_NEAR(tr.x[i][1], e.r, 1e-6);
  }
  const double rate = fittedExponent(tr, Eigen::Vector2d(e.v, e.r), t_p + 1.0, t_p + 3.8);
  RecordProperty("fitted_rate", std::to_string(rate));
  RecordProperty("max_re", std::to_string(roots.max_re));
  EXPECT_NEAR(rate, roots.max_re, 0.05 * std::abs(roots.max_re));
}

int main(int argc, char** argv) {
  // The test starts its own spinner once it has subscribed.
  return sim_testing::RosTestMain(argc, argv, "test_vsc_closed_loop").run(0);
}
