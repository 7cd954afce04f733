// Polls a condition on the wall clock (not sim time, which may stand still): the wait of the
// ROS tests and tools of the suite for connections, messages and states to arrive.
#pragma once

#include <ros/time.h>

namespace sim_testing {

// Returns true as soon as done() holds, false when it still does not after `seconds` of wall
// time; checks every `poll` seconds [s].
template <class Done>
bool waitUntil(Done done, double seconds, double poll = 0.002) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!done()) {
    if (ros::WallTime::now() > end) return false;
    ros::WallDuration(poll).sleep();
  }
  return true;
}

}  // namespace sim_testing
