// Contract of the vsc plant node (rostest, no controller): ~pause holds the clock and the state,
// ~reset restarts the time at 0 from the start state with the perturbation armed again, the
// yaw-moment command is applied and a non-finite one rejected, vsc/steer and vsc/speed take
// valid values and reject the others, dynamic_reconfigure changes u.
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <trailer_msgs/VehicleState.h>
#include <trailer_msgs/YawMoment.h>

#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <vector>

#include "sim_testing/ros_test_main.h"
#include "sim_testing/wall_wait.h"

namespace {

const double kPerturbTime = 0.5;  // perturb/time of the launch file [s]
const double kPerturbDr = 0.05;   // perturb/dr of the launch file [rad/s]

std::mutex g_mutex;
std::vector<trailer_msgs::VehicleState> g_states;

void onState(const trailer_msgs::VehicleState::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_states.push_back(*m);
}

std::vector<trailer_msgs::VehicleState> states() {
  std::lock_guard<std::mutex> l(g_mutex);
  return g_states;
}

// Waits (wall time) until the newest state satisfies `ok`.
bool newestBecomes(const std::function<bool(const trailer_msgs::VehicleState&)>& ok,
                   double wall_seconds) {
  return sim_testing::waitUntil(
      [&] {
        std::lock_guard<std::mutex> l(g_mutex);
        return !g_states.empty() && ok(g_states.back());
      },
      wall_seconds, 0.005);
}

class VscPlantContract : public ::testing::Test {
 protected:
  void SetUp() override {
    mz_pub_ = nh_.advertise<trailer_msgs::YawMoment>("vsc/yaw_moment", 10);
    steer_pub_ = nh_.advertise<std_msgs::Float64>("vsc/steer", 10);
    speed_pub_ = nh_.advertise<std_msgs::Float64>("vsc/speed", 10);
    ASSERT_TRUE(ros::service::waitForService("vsc_plant/reset", ros::Duration(20.0)));
    sim_testing::waitUntil(
        [this] {
          return mz_pub_.getNumSubscribers() > 0 && steer_pub_.getNumSubscribers() > 0 &&
                 speed_pub_.getNumSubscribers() > 0;
        },
        5.0);
    ASSERT_TRUE(newestBecomes([](const auto&) { return true; }, 20.0)) << "no state";
  }
  void publish(ros::Publisher& pub, double value) {
    std_msgs::Float64 m;
    m.data = value;
    pub.publish(m);
  }
  void yawMoment(double Mz) {
    trailer_msgs::YawMoment m;
    m.header.stamp = ros::Time::now();
    m.state_stamp = m.header.stamp;
    m.M_z = Mz;
    mz_pub_.publish(m);
  }
  ros::NodeHandle nh_;
  ros::Publisher mz_pub_, steer_pub_, speed_pub_;
};

TEST_F(VscPlantContract, PauseHoldsTheClockAndTheState) {
  std_srvs::SetBool pause;
  pause.request.data = true;
  ASSERT_TRUE(ros::service::call("vsc_plant/pause", pause));
  EXPECT_TRUE(pause.response.success);
  ros::WallDuration(0.2).sleep();  // a state in flight arrives
  const std::size_t n = states().size();
  const ros::Time t = ros::Time::now();
  ros::WallDuration(0.5).sleep();  // 2 s of sim time at real_time_factor 4
  EXPECT_EQ(states().size(), n) << "states while paused";
  EXPECT_EQ(ros::Time::now(), t) << "/clock moved while paused";
  pause.request.data = false;
  ASSERT_TRUE(ros::service::call("vsc_plant/pause", pause));
  EXPECT_TRUE(newestBecomes([&](const auto& s) { return s.header.stamp > t; }, 5.0))
      << "the run did not go on after unpausing";
}

TEST_F(VscPlantContract, ResetRestartsAtTheStartStateAndArmsThePerturbation) {
  // The start state is the plant's equilibrium: (v, r) does not move before the perturbation.
  ASSERT_TRUE(newestBecomes([](const auto& s) { return s.header.stamp.toSec() > 2.0; }, 20.0));
  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::call("vsc_plant/reset", reset));
  EXPECT_TRUE(reset.response.success);
  ASSERT_TRUE(newestBecomes([](const auto& s) { return s.header.stamp.toSec() < 1.0; }, 20.0))
      << "time did not restart";
  ASSERT_TRUE(newestBecomes(
      [](const auto& s) { return s.header.stamp.toSec() > kPerturbTime + 0.3; }, 20.0));
  std::vector<trailer_msgs::VehicleState> before, after;
  bool restarted = false;
  double last = 0.0;
  for (const auto& s : states()) {
    const double t = s.header.stamp.toSec();
    if (t < last) restarted = true;  // time went back to 0 once
    last = t;
    if (!restarted) continue;
    if (t < kPerturbTime - 0.01) before.push_back(s);
    if (t > kPerturbTime + 0.01) after.push_back(s);
  }
  ASSERT_TRUE(restarted) << "time did not restart";
  ASSERT_GT(before.size(), 10u);
  ASSERT_FALSE(after.empty());
  EXPECT_LT(before.front().header.stamp.toSec(), 0.05) << "the restart is at t = 0";
  for (const auto& s : before) {
    EXPECT_NEAR(s.v, before.front().v, 1e-6) << "at t = " << s.header.stamp.toSec();
    EXPECT_NEAR(s.r, before.front().r, 1e-6) << "at t = " << s.header.stamp.toSec();
  }
  // the perturbation came again: r jumped by about perturb/dr
  EXPECT_GT(std::abs(after.front().r - before.back().r), 0.5 * kPerturbDr);
}

TEST_F(VscPlantContract, YawMomentIsAppliedAndANonFiniteOneRejected) {
  yawMoment(250.0);
  ASSERT_TRUE(newestBecomes([](const auto& s) { return s.M_z == 250.0; }, 5.0));
  yawMoment(std::nan(""));
  yawMoment(std::numeric_limits<double>::infinity());
  ros::WallDuration(0.3).sleep();
  const auto s = states();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().M_z, 250.0) << "the last valid yaw moment is kept";
  yawMoment(0.0);
  EXPECT_TRUE(newestBecomes([](const auto& s) { return s.M_z == 0.0; }, 5.0));
}

TEST_F(VscPlantContract, SteerAndSpeedTopicsTakeValidValuesOnly) {
  const double delta0 = states().back().delta, u0 = states().back().u;
  publish(steer_pub_, 1.5);  // allowed: |delta| < 1 rad
  publish(steer_pub_, std::nan(""));
  publish(speed_pub_, -3.0);  // allowed: (0, 100] m/s
  publish(speed_pub_, 250.0);
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(states().back().delta, delta0);
  EXPECT_EQ(states().back().u, u0);
  publish(steer_pub_, 0.15);
  publish(speed_pub_, 14.0);
  EXPECT_TRUE(newestBecomes([](const auto& s) { return s.delta == 0.15 && s.u == 14.0; }, 5.0));
  publish(steer_pub_, delta0);
  publish(speed_pub_, u0);
  EXPECT_TRUE(newestBecomes([&](const auto& s) { return s.delta == delta0 && s.u == u0; }, 5.0));
}

TEST_F(VscPlantContract, ReconfiguredSpeedTakesEffect) {
  const double u0 = states().back().u;
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::DoubleParameter p;
  p.name = "u";
  p.value = 12.5;
  srv.request.config.doubles.push_back(p);
  ASSERT_TRUE(ros::service::call("vsc_plant/set_parameters", srv));
  EXPECT_TRUE(newestBecomes([](const auto& s) { return s.u == 12.5; }, 5.0));
  srv.request.config.doubles[0].value = u0;
  ASSERT_TRUE(ros::service::call("vsc_plant/set_parameters", srv));
  EXPECT_TRUE(newestBecomes([&](const auto& s) { return s.u == u0; }, 5.0));
}

}  // namespace

int main(int argc, char** argv) {
  sim_testing::RosTestMain m(argc, argv, "test_vsc_plant_node");
  ros::Subscriber sub = m.nh().subscribe("vsc/state", 1000, &onState);
  return m.run(1);
}
