// Contract of the plant node (rostest): state at the set rate, /clock advancing, NaN commands
// rejected while the run goes on, reconfigured V taking effect, reset, bad parameters.
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trailer_msgs/CarTrailerState.h>
#include <trailer_msgs/SetState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "sim_testing/ros_test_main.h"
#include "sim_testing/wall_wait.h"

namespace {

std::mutex g_mutex;
std::vector<trailer_msgs::CarTrailerState> g_states;
std::vector<ros::Time> g_clock;

void onState(const trailer_msgs::CarTrailerState::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_states.push_back(*m);
}
void onClock(const rosgraph_msgs::Clock::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_clock.push_back(m->clock);
}

std::vector<trailer_msgs::CarTrailerState> collect(double wall_seconds) {
  {
    std::lock_guard<std::mutex> l(g_mutex);
    g_states.clear();
    g_clock.clear();
  }
  ros::WallDuration(wall_seconds).sleep();
  std::lock_guard<std::mutex> l(g_mutex);
  return g_states;
}

trailer_msgs::CarTrailerState latest() {
  for (int i = 0; i < 200; ++i) {
    {
      std::lock_guard<std::mutex> l(g_mutex);
      if (!g_states.empty()) return g_states.back();
    }
    ros::WallDuration(0.01).sleep();
  }
  ADD_FAILURE() << "no state";
  return {};
}

void sendSteering(ros::Publisher& pub, double delta) {
  trailer_msgs::SteeringCommand c;
  c.header.stamp = ros::Time::now();
  c.state_stamp = c.header.stamp;
  c.steering_angle = delta;
  pub.publish(c);
}

// Waits (wall time) until the newest state's applied steering equals `delta`.
bool appliedSteeringBecomes(double delta, double wall_timeout) {
  return sim_testing::waitUntil(
      [delta] {
        std::lock_guard<std::mutex> l(g_mutex);
        return !g_states.empty() && g_states.back().delta == delta;
      },
      wall_timeout, 0.01);
}

}  // namespace

TEST(PlantContract, StateIsPublishedAtTheSetRate) {
  const auto states = collect(1.0);
  ASSERT_GT(states.size(), 20u);
  for (std::size_t i = 1; i < states.size(); ++i) {
    const double dt = (states[i].header.stamp - states[i - 1].header.stamp).toSec();
    // publish_every 10 at dt 1 ms: a state every 10 ms of sim time (a dropped message is 20 ms).
    EXPECT_NEAR(std::fmod(dt + 1e-6, 0.010), 0.0, 2e-6) << "at " << i;
    EXPECT_GT(dt, 0.0);
  }
  // real_time_factor 4: about 4 sim seconds per wall second.
  const double sim = (states.back().header.stamp - states.front().header.stamp).toSec();
  EXPECT_GT(sim, 2.0);
  EXPECT_LT(sim, 6.0);
  EXPECT_EQ(states.back().header.frame_id, "odom");
  EXPECT_DOUBLE_EQ(states.back().V, -1.0);
}

TEST(PlantContract, ClockAdvances) {
  collect(0.5);
  std::lock_guard<std::mutex> l(g_mutex);
  ASSERT_GT(g_clock.size(), 10u);
  for (std::size_t i = 1; i < g_clock.size(); ++i) EXPECT_GE(g_clock[i], g_clock[i - 1]);
  EXPECT_GT(g_clock.back(), g_clock.front());
}

TEST(PlantContract, NanCommandIsRejectedAndTheRunGoesOn) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<trailer_msgs::SteeringCommand>("steering_cmd", 10);
  for (int i = 0; i < 100 && pub.getNumSubscribers() == 0; ++i) ros::WallDuration(0.02).sleep();
  sendSteering(pub, 0.0125);
  ASSERT_TRUE(appliedSteeringBecomes(0.0125, 5.0));
  sendSteering(pub, std::nan(""));
  sendSteering(pub, std::numeric_limits<double>::infinity());
  const auto states = collect(0.5);
  ASSERT_GT(states.size(), 10u) << "the run goes on";
  for (const auto& s : states) EXPECT_EQ(s.delta, 0.0125) << "last valid command kept";
  sendSteering(pub, 0.0);
  ASSERT_TRUE(appliedSteeringBecomes(0.0, 5.0));
}

TEST(PlantContract, ReconfiguredSpeedTakesEffect) {
  ros::NodeHandle nh;
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::DoubleParameter v;
  v.name = "V";
  v.value = -2.5;
  srv.request.config.doubles.push_back(v);
  ASSERT_TRUE(ros::service::waitForService("trailer_plant/set_parameters", 5000));
  ASSERT_TRUE(ros::service::call("trailer_plant/set_parameters", srv));
  ros::WallDuration(0.3).sleep();
  const auto states = collect(0.5);
  ASSERT_GT(states.size(), 5u);
  EXPECT_DOUBLE_EQ(states.back().V, -2.5);
  // X' = V cos(psi1): straight reversing at 2.5 m/s.
  const double dX = states.back().X - states.front().X;
  const double dt = (states.back().header.stamp - states.front().header.stamp).toSec();
  EXPECT_NEAR(dX / dt, -2.5, 0.01);

  // V = 0 is refused (singular model): the speed stays.
  srv.request.config.doubles[0].value = 0.0;
  ASSERT_TRUE(ros::service::call("trailer_plant/set_parameters", srv));
  ros::WallDuration(0.3).sleep();
  EXPECT_DOUBLE_EQ(latest().V, -2.5);
}

TEST(PlantContract, ResetPutsThePlantIntoTheGivenState) {
  trailer_msgs::SetState srv;
  srv.request.state.psi2 = 0.05;
  srv.request.state.Y = 0.3;
  ASSERT_TRUE(ros::service::call("trailer_plant/reset", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  ros::WallDuration(0.05).sleep();
  {
    std::lock_guard<std::mutex> l(g_mutex);
    g_states.clear();
  }
  const auto s = latest();
  EXPECT_LT(s.header.stamp.toSec(), 1.0) << "time restarts at 0";
  EXPECT_NEAR(s.Y, 0.3, 0.05);
  srv.request.state.psi2 = 3.0;  // beyond the jackknife limit
  ASSERT_TRUE(ros::service::call("trailer_plant/reset", srv));
  EXPECT_FALSE(srv.response.success);
}

TEST(PlantContract, BadParameterFileMakesTheNodeExitNonZeroNamingTheKey) {
  const std::string load = std::string("rosparam load ") + BAD_VEHICLE_FILE + " /bad_plant";
  ASSERT_EQ(std::system(load.c_str()), 0) << load;
  const std::string cmd = std::string(PLANT_BINARY) + " __name:=bad_plant 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("'l_c'"), std::string::npos) << out;
  EXPECT_NE(out.find("-0.7"), std::string::npos) << out;
  EXPECT_NE(out.find("(0, inf)"), std::string::npos) << out;
}

// A plant started in `ns` (a private namespace loaded with the vehicle file, then `extra`
// rosparam set commands): its exit status and output.
std::pair<int, std::string> runPlant(const std::string& ns, const std::string& extra) {
  const std::string load = std::string("rosparam load ") + VEHICLE_FILE + " /" + ns + extra;
  EXPECT_EQ(std::system(load.c_str()), 0) << load;
  // (timeout: a plant that accepted its parameters would run until killed)
  const std::string cmd = "timeout 20 " + std::string(PLANT_BINARY) + " __name:=" + ns + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, "popen failed"};
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(PlantContract, MisspeltKeyMakesTheNodeExitTwoWithTheNearestKey) {
  const auto r = runPlant("misspelt_plant", " && rosparam set /misspelt_plant/lockstepp true");
  EXPECT_EQ(r.first, 2) << r.second;
  EXPECT_NE(r.second.find("unknown parameter key 'lockstepp' in /misspelt_plant (did you mean "
                          "'lockstep'?)"),
            std::string::npos)
      << r.second;
}

TEST(PlantContract, WhatARunningPlantLeftInItsNamespaceIsKnown) {
  // The namespace of the running plant (its launch parameters and what its reconfigure server
  // set) copied to a fresh name, plus one unknown key: only that key is reported (and the
  // plant exits before it would publish /clock next to the running one).
  const std::string dump = "/tmp/plant_contract_ns_" + std::to_string(getpid()) + ".yaml";
  const std::string copy = "rosparam dump " + dump + " /trailer_plant";
  ASSERT_EQ(std::system(copy.c_str()), 0) << copy;
  const auto r = runPlant("restarted_plant", " && rosparam load " + dump +
                                                 " /restarted_plant && rosparam set "
                                                 "/restarted_plant/not_a_plant_key 1");
  std::remove(dump.c_str());
  EXPECT_EQ(r.first, 2) << r.second;
  EXPECT_NE(r.second.find("unknown parameter key 'not_a_plant_key' in /restarted_plant"),
            std::string::npos)
      << r.second;
  EXPECT_EQ(r.second.find("unknown parameter key '", r.second.find("not_a_plant_key") + 1),
            std::string::npos)
      << "only one unknown key: " << r.second;
}

int main(int argc, char** argv) {
  sim_testing::RosTestMain m(argc, argv, "test_plant_node");
  ros::Subscriber s1 = m.nh().subscribe("state", 1000, onState);
  ros::Subscriber s2 = m.nh().subscribe("/clock", 1000, onClock);
  return m.run(1, 0.5);
}
