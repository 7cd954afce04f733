// A recorder that loses nothing. `rosbag record` subscribes with a queue of 100 messages and
// drops the oldest when it falls behind; a lockstep simulation publishes thousands of states per
// wall second on a 2-core machine, and the main job's bag missed about 11 % of them, among them
// the first 0.27 s. This class subscribes with an unbounded queue, writes every message as it
// comes, and on a stop request (SIGINT: roslaunch's shutdown) keeps reading until nothing has
// arrived for a quiet period, then closes the bag. The bag is NAME.bag.active until it is
// complete. Its main is nodes/recorder.cpp:
//   recorder (-O NAME[.bag] | -o PREFIX) TOPIC [TOPIC ...]
#pragma once

#include <ros/ros.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "launch_configs/recorder_options.h"

namespace launch_configs {

class Recorder {
 public:
  // Opens o.bag + ".active" and subscribes o.topics (resolved in nh). Throws
  // rosbag::BagException when the bag cannot be opened.
  Recorder(ros::NodeHandle& nh, const RecorderOptions& o);

  // Serves the global callback queue until stop is set or ROS shuts down, then drains: what the
  // subscriptions have received, and what is still in flight from publishers (until nothing has
  // arrived for 0.5 s, at most 10 s).
  void recordUntil(const std::atomic<bool>& stop);

  // Closes the bag and gives it its final name; returns the number of messages written.
  long close();

  ros::WallTime lastMessage() const { return last_; }

 private:
  void subscribe(ros::NodeHandle& nh, const std::string& topic);
  void write(const std::string& topic, const ros::MessageEvent<topic_tools::ShapeShifter const>& e);
  void drain();

  std::string path_;
  rosbag::Bag bag_;
  std::vector<ros::Subscriber> subs_;
  std::map<std::string, long> counts_;  // per resolved topic
  ros::WallTime last_ = ros::WallTime::now();
};

}  // namespace launch_configs
