// rig_emulator node: the rig's real-time controller in software, on loopback only. Runs
// RigEmulator at its dt (1 kHz) paced by the monotonic clock, answers the driver over UDP
// (protocol v1), publishes the true state on ~truth (delta = the servo's actual position).
// Services: ~link_drop, ~estop_button (std_srvs/SetBool), ~reset (trailer_msgs/SetState).
// dynamic_reconfigure: fault injection.
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "rig_driver/EmulatorReconfigureConfig.h"
#include "rig_driver/node_params.h"
#include "rig_driver/udp_socket.h"
#include "trailer_dynamics/ros_params.h"
#include "trailer_dynamics/state_outputs.h"
#include "trailer_msgs/CarTrailerState.h"
#include "trailer_msgs/SetState.h"

namespace rig_driver {
namespace {

namespace td = trailer_dynamics;

class EmulatorNode {
 public:
  EmulatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh),
        pnh_(pnh),
        p_(emulatorNodeParamsFromMap(td::loadParamMap(pnh))),
        emu_(p_.core),
        socket_(loopbackOnly(p_.rig_host, p_.rig_port, "rig"),
                loopbackOnly(p_.driver_host, p_.driver_port, "driver")) {
    truth_pub_ = pnh_.advertise<trailer_msgs::CarTrailerState>("truth", 100);
    target_pub_ = pnh_.advertise<std_msgs::Float64>("servo_target", 100);
    armed_pub_ = pnh_.advertise<std_msgs::Bool>("armed", 100);
    srv_drop_ = pnh_.advertiseService("link_drop", &EmulatorNode::onLinkDrop, this);
    srv_estop_ = pnh_.advertiseService("estop_button", &EmulatorNode::onEstopButton, this);
    srv_reset_ = pnh_.advertiseService("reset", &EmulatorNode::onReset, this);

    reconfigure_ =
        std::make_unique<dynamic_reconfigure::Server<rig_driver::EmulatorReconfigureConfig>>(
            reconfigure_mutex_, pnh_);
    const FaultConfig& f = p_.core.measurement_faults;
    rig_driver::EmulatorReconfigureConfig ec;
    ec.loss = f.loss;
    ec.duplicate = f.duplicate;
    ec.reorder = f.reorder;
    ec.corrupt = f.corrupt;
    ec.extra_delay = f.extra_delay;
    ec.jitter = f.jitter;
    ec.command_loss = p_.core.command_faults.loss;
    ec.link_drop = f.link_drop;
    reconfigure_->updateConfig(ec);
    reconfigure_->setCallback([this](rig_driver::EmulatorReconfigureConfig& c, uint32_t) {
      FaultConfig m = p_.core.measurement_faults, k = p_.core.command_faults;
      m.loss = c.loss;
      m.duplicate = c.duplicate;
      m.reorder = c.reorder;
      m.corrupt = c.corrupt;
      m.extra_delay = c.extra_delay;
      m.jitter = c.jitter;
      k.loss = c.command_loss;
      m.link_drop = k.link_drop = c.link_drop;
      std::lock_guard<std::mutex> lock(pending_mutex_);
      pending_faults_ = std::make_pair(m, k);
    });

    ROS_INFO(
        "rig_emulator: Table 2 model at %g Hz, V = %g m/s, measurements every %d steps, "
        "bound %s, driver %s, loss %g, link_drop %d",
        1.0 / p_.core.dt, p_.core.V, p_.core.measurement_every,
        toString(socket_.localAddress()).c_str(), toString(socket_.peer()).c_str(), f.loss,
        int(f.link_drop));
    loop_ = std::thread([this] { run(); });
  }

  ~EmulatorNode() {
    stop_ = true;
    if (loop_.joinable()) loop_.join();
  }

 private:
  static sockaddr_in loopbackOnly(const std::string& host, int port, const std::string& what) {
    const sockaddr_in a = makeAddress(host, port, what);
    if (!isLoopback(a))
      throw UdpError("parameter '" + what + "_host' = '" + host +
                     "': the emulator only uses loopback addresses (127.0.0.0/8)");
    return a;
  }

  void run() {
    timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    const long step_ns = std::lround(p_.core.dt * 1e9);
    std::uint8_t buf[kMaxDatagram];
    long measurements = 0;
    while (!stop_ && ros::ok()) {
      next.tv_nsec += step_ns;
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now;
      clock_gettime(CLOCK_MONOTONIC, &now);
      const double behind = (now.tv_sec - next.tv_sec) + 1e-9 * (now.tv_nsec - next.tv_nsec);
      if (behind > 0.05) {  // starved (loaded machine): resume from now instead of bursting
        next = now;
        ++overruns_;
        ROS_WARN_THROTTLE(5.0, "rig_emulator: %.0f ms behind real time (%ld overruns)",
                          1e3 * behind, overruns_);
      }
      std::optional<trailer_msgs::CarTrailerState> truth;
      std_msgs::Float64 target;
      std_msgs::Bool armed;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        applyPending();
        for (;;) {
          const UdpSocket::Datagram d = socket_.receive(buf, sizeof buf, 0);
          if (d.size == 0) break;
          if (d.from_peer)
            emu_.onDatagram(emu_.time(), buf, d.size);
          else
            ++foreign_;
        }
        emu_.step();
        for (std::size_t n; (n = emu_.popOutgoing(emu_.time(), buf)) != 0;) socket_.send(buf, n);
        if (++steps_ % p_.core.measurement_every == 0 && ++measurements % p_.truth_every == 0)
          truth = truthMessage();
        target.data = emu_.servoTarget();
        armed.data = emu_.armed();
      }
      if (truth) {
        truth_pub_.publish(*truth);
        target_pub_.publish(target);
        armed_pub_.publish(armed);
      }
    }
  }

  trailer_msgs::CarTrailerState truthMessage() const {
    const td::State& x = emu_.state();
    trailer_msgs::CarTrailerState m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = "odom";
    m.X = x[td::kX];
    m.Y = x[td::kY];
    m.psi1 = x[td::kPsi1];
    m.psi2 = x[td::kPsi2];
    m.sigma1 = x[td::kSigma1];
    m.sigma2 = x[td::kSigma2];
    m.sigma3 = x[td::kSigma3];
    m.delta = emu_.servoPosition();
    m.V = p_.core.V;
    m.jackknifed = std::abs(x[td::kPsi2]) > p_.core.jackknife_limit;
    return m;
  }

  void applyPending() {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    if (!pending_faults_) return;
    emu_.setMeasurementFaults(pending_faults_->first);
    emu_.setCommandFaults(pending_faults_->second);
    pending_faults_.reset();
  }

  bool onLinkDrop(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    emu_.setLinkDrop(req.data);
    res.success = true;
    res.message = req.data ? "link dropped (both directions)" : "link restored";
    ROS_WARN("rig_emulator: %s", res.message.c_str());
    return true;
  }

  bool onEstopButton(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    emu_.setHardwareEstop(req.data);
    res.success = true;
    res.message = req.data ? "hardware e-stop pressed" : "hardware e-stop released";
    return true;
  }

  bool onReset(trailer_msgs::SetState::Request& req, trailer_msgs::SetState::Response& res) {
    const std::optional<td::State> x = td::toModelState(req.state);
    if (!x) {
      res.success = false;
      res.message = "state has a non-finite value";
      return true;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    emu_.reset(*x, std::clamp(req.state.delta, -p_.core.steering_limit, p_.core.steering_limit));
    res.success = true;
    res.message = "state set";
    return true;
  }

  ros::NodeHandle nh_, pnh_;
  EmulatorNodeParams p_;
  std::mutex mutex_;  // guards emu_
  RigEmulator emu_;
  UdpSocket socket_;
  ros::Publisher truth_pub_, target_pub_, armed_pub_;
  ros::ServiceServer srv_drop_, srv_estop_, srv_reset_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<rig_driver::EmulatorReconfigureConfig>> reconfigure_;
  std::mutex pending_mutex_;
  std::optional<std::pair<FaultConfig, FaultConfig>> pending_faults_;
  std::atomic<bool> stop_{false};
  long steps_ = 0, overruns_ = 0;
  std::uint64_t foreign_ = 0;
  std::thread loop_;
};

}  // namespace
}  // namespace rig_driver

int main(int argc, char** argv) {
  ros::init(argc, argv, "rig_emulator");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<rig_driver::EmulatorNode> node;
  try {
    node = std::make_unique<rig_driver::EmulatorNode>(nh, pnh);
  } catch (const trailer_dynamics::ParamError& e) {
    ROS_FATAL("rig_emulator: bad parameter: %s", e.what());
    return 2;
  } catch (const rig_driver::UdpError& e) {
    ROS_FATAL("rig_emulator: %s", e.what());
    return 2;
  }
  ros::spin();
  node.reset();
  return 0;
}
