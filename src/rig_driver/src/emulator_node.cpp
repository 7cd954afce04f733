// The rig_emulator node (see rig_driver/emulator_node.h).
#include "rig_driver/emulator_node.h"

#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "rig_driver/EmulatorReconfigureConfig.h"
#include "rig_driver/node_params.h"
#include "rig_rt/sim_control.h"
#include "sim_ros/ros_params.h"
#include "trailer_msgs/CarTrailerState.h"
#include "trailer_msgs/SetState.h"

namespace rig_driver {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

class EmulatorNode::Impl {
 public:
  Impl(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh),
        pnh_(pnh),
        p_(emulatorNodeParamsFromMap(
            sim_ros::loadParamMap<rig_driver::EmulatorReconfigureConfig>(pnh))),
        client_(p_.control_socket),
        meas_faults_(p_.measurement_faults),
        cmd_faults_(p_.command_faults) {
    truth_pub_ = pnh_.advertise<trailer_msgs::CarTrailerState>("truth", 100);
    target_pub_ = pnh_.advertise<std_msgs::Float64>("servo_target", 100);
    armed_pub_ = pnh_.advertise<std_msgs::Bool>("armed", 100);
    reader_ = std::thread([this] { readLoop(); });
    // Wait for rig_rt (it may still be starting).
    const auto end = Clock::now() + std::chrono::duration<double>(p_.connect_timeout);
    std::string r;
    while (!connected_ && Clock::now() < end && ros::ok()) {
      hello();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!connected_)
      throw std::runtime_error("no answer from rig_rt on its control socket '" + p_.control_socket +
                               "' within " + std::to_string(p_.connect_timeout) + " s");
    std::string port_file;
    pnh_.param<std::string>("port_file", port_file, "");
    if (!port_file.empty()) {
      int port = 0;
      std::ifstream f(port_file);
      if (f >> port) pnh_.setParam("rig_port", port);
    }

    srv_drop_ = pnh_.advertiseService("link_drop", &Impl::onLinkDrop, this);
    srv_estop_ = pnh_.advertiseService("estop_button", &Impl::onEstopButton, this);
    srv_reset_ = pnh_.advertiseService("reset", &Impl::onReset, this);
    reconfigure_ =
        std::make_unique<dynamic_reconfigure::Server<rig_driver::EmulatorReconfigureConfig>>(
            reconfigure_mutex_, pnh_);
    rig_driver::EmulatorReconfigureConfig ec;
    ec.loss = meas_faults_.loss;
    ec.duplicate = meas_faults_.duplicate;
    ec.reorder = meas_faults_.reorder;
    ec.corrupt = meas_faults_.corrupt;
    ec.extra_delay = meas_faults_.extra_delay;
    ec.jitter = meas_faults_.jitter;
    ec.command_loss = cmd_faults_.loss;
    ec.link_drop = meas_faults_.link_drop;
    reconfigure_->updateConfig(ec);
    reconfigure_->setCallback([this](rig_driver::EmulatorReconfigureConfig& c, uint32_t) {
      std::lock_guard<std::mutex> lock(faults_mutex_);
      meas_faults_.loss = c.loss;
      meas_faults_.duplicate = c.duplicate;
      meas_faults_.reorder = c.reorder;
      meas_faults_.corrupt = c.corrupt;
      meas_faults_.extra_delay = c.extra_delay;
      meas_faults_.jitter = c.jitter;
      cmd_faults_.loss = c.command_loss;
      meas_faults_.link_drop = cmd_faults_.link_drop = c.link_drop;
      const std::string reply = call(formatFaults(meas_faults_, cmd_faults_));
      if (reply != "ok faults") ROS_ERROR("rig_emulator: fault settings: %s", reply.c_str());
    });
    ROS_INFO("rig_emulator: forwarding to rig_rt at %s (V = %g m/s), loss %g, link_drop %d",
             p_.control_socket.c_str(), V_.load(), meas_faults_.loss, int(meas_faults_.link_drop));
  }

  ~Impl() {
    stop_ = true;
    if (reader_.joinable()) reader_.join();
  }

 private:
  void hello() { client_.send("hello"); }

  // Sends one request and waits for its reply (or "error timeout").
  std::string call(const std::string& msg) {
    std::lock_guard<std::mutex> one(call_mutex_);
    std::unique_lock<std::mutex> lock(reply_mutex_);
    reply_.reset();
    if (!client_.send(msg)) return "error rig_rt's control socket refused the message";
    // The answer to this request: "ok <command>" or "error ..." (a late "ok faults" of a hello
    // is not taken for it).
    const std::string ok = "ok " + rig_rt::splitWords(msg).at(0);
    const bool got = reply_cv_.wait_for(lock, std::chrono::seconds(2), [&] {
      if (reply_ && reply_->compare(0, ok.size(), ok) != 0 && reply_->compare(0, 5, "error") != 0)
        reply_.reset();
      return reply_.has_value();
    });
    if (!got) return "error timeout: rig_rt did not answer";
    return *reply_;
  }

  void readLoop() {
    std::string m;
    auto last_tel = Clock::now();
    long n = 0;
    while (!stop_) {
      if (client_.receive(m, 100)) {
        if (m.compare(0, 6, "truth ") == 0) {
          last_tel = Clock::now();
          if (++n % p_.truth_every == 0) publishTruth(m);
        } else if (m.compare(0, 8, "ok hello") == 0) {
          onHello(m);
        } else {
          std::lock_guard<std::mutex> lock(reply_mutex_);
          reply_ = m;
          reply_cv_.notify_all();
        }
      }
      // rig_rt restarted (or not yet there): say hello again, then the faults follow.
      if (connected_ && Clock::now() - last_tel > std::chrono::milliseconds(500)) {
        hello();
        last_tel = Clock::now();
      }
    }
  }

  void onHello(const std::string& m) {
    const std::vector<std::string> w = rig_rt::splitWords(m);
    if (w.size() >= 8) {
      V_ = std::atof(w[3].c_str());
      jackknife_limit_ = std::atof(w[5].c_str());
    }
    const bool first = !connected_.exchange(true);
    // The fault settings go to every (re)started rig_rt; the reply is consumed by readLoop.
    std::string f;
    {
      std::lock_guard<std::mutex> lock(faults_mutex_);
      f = formatFaults(meas_faults_, cmd_faults_);
    }
    client_.send(f);
    if (!first) ROS_WARN("rig_emulator: rig_rt answered again (restarted?): fault settings sent");
  }

  void publishTruth(const std::string& m) {
    const std::vector<std::string> w = rig_rt::splitWords(m);
    if (w.size() != 14) return;
    double v[13];
    for (int i = 0; i < 13; ++i) v[i] = std::atof(w[1 + i].c_str());
    trailer_msgs::CarTrailerState s;
    s.header.stamp = ros::Time::now();
    s.header.frame_id = "odom";
    s.X = v[1];
    s.Y = v[2];
    s.psi1 = v[3];
    s.psi2 = v[4];
    s.sigma1 = v[5];
    s.sigma2 = v[6];
    s.sigma3 = v[7];
    s.delta = v[8];
    s.V = V_;
    s.jackknifed = v[11] != 0.0;
    std_msgs::Float64 target;
    target.data = v[9];
    std_msgs::Bool armed;
    armed.data = v[10] != 0.0;
    truth_pub_.publish(s);
    target_pub_.publish(target);
    armed_pub_.publish(armed);
  }

  bool onSetBool(const char* what, bool on, std_srvs::SetBool::Response& res) {
    const std::string r = call(std::string(what) + (on ? " 1" : " 0"));
    res.success = r.compare(0, 2, "ok") == 0;
    res.message = res.success ? std::string(what) + (on ? " on" : " off") : r;
    return true;
  }

  bool onLinkDrop(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    onSetBool("link_drop", req.data, res);
    if (res.success) {
      std::lock_guard<std::mutex> lock(faults_mutex_);
      meas_faults_.link_drop = cmd_faults_.link_drop = req.data;
      res.message = req.data ? "link dropped (both directions)" : "link restored";
    }
    ROS_WARN("rig_emulator: %s", res.message.c_str());
    return true;
  }

  bool onEstopButton(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    onSetBool("estop_button", req.data, res);
    if (res.success)
      res.message = req.data ? "hardware e-stop pressed" : "hardware e-stop released";
    return true;
  }

  bool onReset(trailer_msgs::SetState::Request& req, trailer_msgs::SetState::Response& res) {
    const auto& s = req.state;
    for (double x : {s.X, s.Y, s.psi1, s.psi2, s.sigma1, s.sigma2, s.sigma3, s.delta}) {
      if (!std::isfinite(x)) {
        res.success = false;
        res.message = "state has a non-finite value";
        return true;
      }
    }
    char b[512];
    std::snprintf(b, sizeof b, "reset %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g", s.X, s.Y,
                  s.psi1, s.psi2, s.sigma1, s.sigma2, s.sigma3, s.delta);
    const std::string r = call(b);
    res.success = r == "ok reset";
    res.message = res.success ? "state set" : r;
    return true;
  }

  ros::NodeHandle nh_, pnh_;
  EmulatorNodeParams p_;
  rig_rt::SimControlClient client_;
  std::mutex faults_mutex_;  // guards the fault settings
  FaultConfig meas_faults_, cmd_faults_;
  std::mutex call_mutex_, reply_mutex_;
  std::condition_variable reply_cv_;
  std::optional<std::string> reply_;
  std::atomic<bool> connected_{false}, stop_{false};
  std::atomic<double> V_{0.0}, jackknife_limit_{0.0};
  ros::Publisher truth_pub_, target_pub_, armed_pub_;
  ros::ServiceServer srv_drop_, srv_estop_, srv_reset_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<rig_driver::EmulatorReconfigureConfig>> reconfigure_;
  std::thread reader_;
};

EmulatorNode::EmulatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : impl_(std::make_unique<Impl>(nh, pnh)) {}

EmulatorNode::~EmulatorNode() = default;

}  // namespace rig_driver
