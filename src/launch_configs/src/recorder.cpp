// The lossless recorder (see launch_configs/recorder.h).
#include "launch_configs/recorder.h"

#include <ros/callback_queue.h>

#include <cstdio>

namespace launch_configs {
namespace {

const ros::WallDuration kQuiet(0.5);      // drained when nothing arrived for this long
const ros::WallDuration kMaxDrain(10.0);  // at most this long after the signal

}  // namespace

Recorder::Recorder(ros::NodeHandle& nh, const RecorderOptions& o) : path_(o.bag) {
  bag_.open(path_ + ".active", rosbag::bagmode::Write);
  for (const std::string& topic : o.topics) subscribe(nh, topic);
}

void Recorder::subscribe(ros::NodeHandle& nh, const std::string& topic) {
  const std::string resolved = nh.resolveName(topic);
  ros::SubscribeOptions so;
  so.topic = resolved;
  so.queue_size = 0;  // unbounded: nothing is dropped while this node writes
  so.md5sum = ros::message_traits::md5sum<topic_tools::ShapeShifter>();
  so.datatype = ros::message_traits::datatype<topic_tools::ShapeShifter>();
  so.helper = boost::make_shared<
      ros::SubscriptionCallbackHelperT<const ros::MessageEvent<topic_tools::ShapeShifter const>&>>(
      [this, resolved](const ros::MessageEvent<topic_tools::ShapeShifter const>& e) {
        write(resolved, e);
      });
  so.transport_hints = ros::TransportHints().tcpNoDelay();
  subs_.push_back(nh.subscribe(so));
  counts_[resolved] = 0;
}

void Recorder::recordUntil(const std::atomic<bool>& stop) {
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (!stop && ros::ok()) queue->callAvailable(ros::WallDuration(0.1));
  drain();
}

void Recorder::drain() {
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  const ros::WallTime signalled = ros::WallTime::now();
  queue->callAvailable();
  while (ros::ok() && ros::WallTime::now() - signalled < kMaxDrain &&
         (!queue->isEmpty() || ros::WallTime::now() - lastMessage() < kQuiet)) {
    queue->callAvailable(ros::WallDuration(0.05));
  }
}

long Recorder::close() {
  subs_.clear();
  bag_.close();
  if (std::rename((path_ + ".active").c_str(), path_.c_str()) != 0) {
    ROS_ERROR("recorder: cannot rename %s.active to %s", path_.c_str(), path_.c_str());
  }
  long n = 0;
  for (const auto& kv : counts_) {
    ROS_INFO("recorder: %s: %ld messages", kv.first.c_str(), kv.second);
    n += kv.second;
  }
  ROS_INFO("recorder: wrote %ld messages to %s", n, path_.c_str());
  return n;
}

void Recorder::write(const std::string& topic,
                     const ros::MessageEvent<topic_tools::ShapeShifter const>& e) {
  ros::Time t = ros::Time::now();            // receipt time (sim time with use_sim_time)
  if (t < ros::TIME_MIN) t = ros::TIME_MIN;  // a bag cannot hold time 0 (sim time at start)
  try {
    bag_.write(topic, t, *e.getConstMessage(), e.getConnectionHeaderPtr());
    ++counts_[topic];
  } catch (const rosbag::BagException& ex) {
    ROS_ERROR_THROTTLE(1.0, "recorder: cannot write a message of %s: %s", topic.c_str(), ex.what());
  }
  last_ = ros::WallTime::now();
}

}  // namespace launch_configs
