// The gtest main of a rostest node: gtest's and ROS's arguments, the node, an AsyncSpinner
// around RUN_ALL_TESTS(). Header-only; the test links gtest and ${catkin_LIBRARIES} (roscpp).
//
//   int main(int argc, char** argv) {
//     sim_testing::RosTestMain m(argc, argv, "test_plant_node");  // InitGoogleTest, ros::init
//     ros::Subscriber s = m.nh().subscribe("state", 1000, onState);  // before spinning
//     return m.run();  // AsyncSpinner(1) started, RUN_ALL_TESTS(), spinner stopped
//   }
#pragma once

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <memory>
#include <string>

namespace sim_testing {

class RosTestMain {
 public:
  // gtest takes its flags out of argv first, ros::init then its remappings (__name:= ...).
  RosTestMain(int& argc, char** argv, const std::string& node_name) {
    testing::InitGoogleTest(&argc, argv);
    ros::init(argc, argv, node_name);
  }

  // The node's handle (created on first use, after ros::init).
  ros::NodeHandle& nh() {
    if (!nh_) nh_ = std::make_unique<ros::NodeHandle>();
    return *nh_;
  }

  // Runs the tests with `spinner_threads` AsyncSpinner threads serving the global callback
  // queue (0: none, the tests spin themselves), after waiting `settle_s` [s] of wall time for
  // the subscriptions made before to connect. The node is up (nh() holds it) from before the
  // first test to after the last. Returns RUN_ALL_TESTS().
  int run(int spinner_threads = 1, double settle_s = 0.0) {
    nh();
    std::unique_ptr<ros::AsyncSpinner> spinner;
    if (spinner_threads > 0) {
      spinner = std::make_unique<ros::AsyncSpinner>(spinner_threads);
      spinner->start();
    }
    if (settle_s > 0.0) ros::WallDuration(settle_s).sleep();
    const int r = RUN_ALL_TESTS();
    if (spinner) spinner->stop();
    return r;
  }

 private:
  std::unique_ptr<ros::NodeHandle> nh_;
};

}  // namespace sim_testing
