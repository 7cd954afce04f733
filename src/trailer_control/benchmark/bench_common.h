// Helpers shared by the controller's ROS benchmarks: own flags, child processes, parameters.
#pragma once

#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <ros/ros.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "sim_core/param_file.h"

extern char** environ;

namespace trailer_control {
namespace bench {

// Removes --name=value or --name value from argv; returns the value or `fallback`.
inline std::string takeFlag(int* argc, char** argv, const std::string& name,
                            const std::string& fallback) {
  std::string value = fallback;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    int used = 0;
    if (a == "--" + name && i + 1 < *argc) {
      value = argv[i + 1];
      used = 2;
    } else if (a.rfind("--" + name + "=", 0) == 0) {
      value = a.substr(name.size() + 3);
      used = 1;
    }
    if (used) {
      for (int j = i; j + used < *argc; ++j) argv[j] = argv[j + used];
      *argc -= used;
      --i;
    }
  }
  return value;
}

// A child process (a ROS node started with rosrun); terminated by its pid on destruction.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    std::vector<char*> av;
    for (const auto& a : args) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    if (posix_spawnp(&pid_, av[0], nullptr, nullptr, av.data(), environ) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGINT);
      int status = 0;
      for (int i = 0; i < 50 && waitpid(pid_, &status, WNOHANG) == 0; ++i) usleep(100000);
      if (waitpid(pid_, &status, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
      }
    }
  }
  bool ok() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

// Puts every key of a vehicle file under `ns` on the parameter server.
inline void setVehicleParams(const std::string& file, const std::string& ns) {
  const sim_core::ParamMap m = sim_core::loadParamFile(file);
  for (const auto& kv : m.numbers) ros::param::set(ns + "/" + kv.first, kv.second);
}

// Starts a private ROS master on a free port and points ROS_MASTER_URI (this process and its
// children) at it, so that a benchmark never disturbs, or is disturbed by, another master.
inline std::unique_ptr<Child> privateMaster() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    return nullptr;
  }
  const std::string port = std::to_string(ntohs(a.sin_port));
  close(fd);
  setenv("ROS_MASTER_URI", ("http://127.0.0.1:" + port).c_str(), 1);
  auto master =
      std::make_unique<Child>(std::vector<std::string>{"rosmaster", "--core", "-p", port});
  return master;
}

// Waits (wall time) until the master answers.
inline bool waitForMaster(double seconds) {
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!ros::master::check()) {
    if (ros::WallTime::now() > until) return false;
    ros::WallDuration(0.1).sleep();
  }
  return true;
}

// main() of a ROS benchmark: a private master, ros::init as `name` (with use_sim_time set first
// when asked, so that in-process nodelets run on sim time), a spinner, the benchmarks. Exit 2
// when no master comes up.
inline int runBenchmarks(int argc, char** argv, const char* name, bool use_sim_time) {
  const auto master = privateMaster();
  ros::init(argc, argv, name, ros::init_options::AnonymousName);
  if (!master || !waitForMaster(20.0)) {
    std::fprintf(stderr, "%s: cannot start a ROS master (rosmaster)\n", name);
    return 2;
  }
  if (use_sim_time) ros::param::set("/use_sim_time", true);
  ros::start();
  ros::AsyncSpinner spinner(1);
  spinner.start();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  spinner.stop();
  ros::shutdown();
  return 0;
}

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace bench
}  // namespace trailer_control
