// A recorder that loses nothing. `rosbag record` subscribes with a queue of 100 messages and
// drops the oldest when it falls behind; a lockstep simulation publishes thousands of states per
// wall second on a 2-core machine, and the main job's bag missed about 11 % of them, among them
// the first 0.27 s. This node subscribes with an unbounded queue, writes every message as it
// comes, and on SIGINT (roslaunch's shutdown) keeps reading until nothing has arrived for
// kQuiet, then closes the bag. The bag is NAME.bag.active until it is complete.
//   recorder (-O NAME[.bag] | -o PREFIX) TOPIC [TOPIC ...]
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>

#include "launch_configs/recorder_options.h"

namespace launch_configs {
namespace {

const ros::WallDuration kQuiet(0.5);      // drained when nothing arrived for this long
const ros::WallDuration kMaxDrain(10.0);  // at most this long after the signal
std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

class Recorder {
 public:
  Recorder(ros::NodeHandle& nh, const RecorderOptions& o) : path_(o.bag) {
    bag_.open(path_ + ".active", rosbag::bagmode::Write);
    for (const std::string& topic : o.topics) {
      const std::string resolved = nh.resolveName(topic);
      ros::SubscribeOptions so;
      so.topic = resolved;
      so.queue_size = 0;  // unbounded: nothing is dropped while this node writes
      so.md5sum = ros::message_traits::md5sum<topic_tools::ShapeShifter>();
      so.datatype = ros::message_traits::datatype<topic_tools::ShapeShifter>();
      so.helper = boost::make_shared<ros::SubscriptionCallbackHelperT<
          const ros::MessageEvent<topic_tools::ShapeShifter const>&>>(
          [this, resolved](const ros::MessageEvent<topic_tools::ShapeShifter const>& e) {
            write(resolved, e);
          });
      so.transport_hints = ros::TransportHints().tcpNoDelay();
      subs_.push_back(nh.subscribe(so));
      counts_[resolved] = 0;
    }
  }

  // Closes the bag and gives it its final name; returns the number of messages written.
  long close() {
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

  ros::WallTime lastMessage() const { return last_; }

 private:
  void write(const std::string& topic,
             const ros::MessageEvent<topic_tools::ShapeShifter const>& e) {
    ros::Time t = ros::Time::now();            // receipt time (sim time with use_sim_time)
    if (t < ros::TIME_MIN) t = ros::TIME_MIN;  // a bag cannot hold time 0 (sim time at start)
    try {
      bag_.write(topic, t, *e.getConstMessage(), e.getConnectionHeaderPtr());
      ++counts_[topic];
    } catch (const rosbag::BagException& ex) {
      ROS_ERROR_THROTTLE(1.0, "recorder: cannot write a message of %s: %s", topic.c_str(),
                         ex.what());
    }
    last_ = ros::WallTime::now();
  }

  std::string path_;
  rosbag::Bag bag_;
  std::vector<ros::Subscriber> subs_;
  std::map<std::string, long> counts_;  // per resolved topic
  ros::WallTime last_ = ros::WallTime::now();
};

}  // namespace
}  // namespace launch_configs

int main(int argc, char** argv) {
  ros::init(argc, argv, "recorder", ros::init_options::NoSigintHandler);
  launch_configs::RecorderOptions opt;
  try {
    opt = launch_configs::parseRecorderArgs(std::vector<std::string>(argv + 1, argv + argc),
                                            std::time(nullptr));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "recorder: %s\n%s\n", e.what(), launch_configs::kRecorderUsage);
    return 2;
  }
  std::signal(SIGINT, launch_configs::onSignal);
  std::signal(SIGTERM, launch_configs::onSignal);
  ros::NodeHandle nh;
  std::unique_ptr<launch_configs::Recorder> rec;
  try {
    rec = std::make_unique<launch_configs::Recorder>(nh, opt);
  } catch (const rosbag::BagException& e) {
    std::fprintf(stderr, "recorder: cannot open %s.active for writing: %s\n", opt.bag.c_str(),
                 e.what());
    return 1;
  }
  ROS_INFO("recorder: recording %zu topic(s) to %s", opt.topics.size(), opt.bag.c_str());
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (!launch_configs::g_stop && ros::ok()) queue->callAvailable(ros::WallDuration(0.1));
  // Drain: what the subscriptions have received, and what is still in flight from publishers.
  const ros::WallTime signalled = ros::WallTime::now();
  queue->callAvailable();
  while (
      ros::ok() && ros::WallTime::now() - signalled < launch_configs::kMaxDrain &&
      (!queue->isEmpty() || ros::WallTime::now() - rec->lastMessage() < launch_configs::kQuiet)) {
    queue->callAvailable(ros::WallDuration(0.05));
  }
  rec->close();
  ros::shutdown();
  return 0;
}
