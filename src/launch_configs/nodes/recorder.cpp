// recorder node: the lossless recorder (launch_configs::Recorder, launch_configs/recorder.h).
//   recorder (-O NAME[.bag] | -o PREFIX) TOPIC [TOPIC ...]
// Exits 2 on a bad command line, 1 when the bag cannot be opened.
#include <ros/ros.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>

#include "launch_configs/recorder.h"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

}  // namespace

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
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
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
  rec->recordUntil(g_stop);
  rec->close();
  ros::shutdown();
  return 0;
}
