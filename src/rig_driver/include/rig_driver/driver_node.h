// The rig_driver node: the ROS side of the treadmill rig. Publishes what the simulation plant
// publishes (state, joint_states, odom, tf) plus rig_raw, subscribes steering_cmd, and talks to
// the rig's real-time controller over UDP (protocol v2 with the key of ~key_file, or v1 with
// ~allow_unauthenticated; rig_rt/doc/protocol.md). All decisions are made by RigDriverCore;
// this class wires sockets, topics, services, diagnostics and reconfigure. Its main is
// nodes/rig_driver.cpp.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <boost/thread/recursive_mutex.hpp>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "rig_driver/DriverReconfigureConfig.h"
#include "rig_driver/node_params.h"
#include "rig_driver/udp_socket.h"
#include "trailer_dynamics/state_outputs.h"
#include "trailer_msgs/SteeringCommand.h"

namespace rig_driver {

class DriverNode {
 public:
  // Throws sim_core::ParamError on bad parameters and UdpError when the socket cannot be set up
  // (the caller reports them and exits non-zero). Starts the I/O thread.
  DriverNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~DriverNode();

  // Stops the I/O loop, then tells the rig: neutral steering, disarmed. Idempotent.
  void shutdown();

 private:
  // Setup (constructor).
  void advertise();
  void setupDiagnostics();
  void setupReconfigure();
  void reportLink();

  // I/O thread.
  void ioLoop();
  void followPortFile(double t);  // a rig restarted on another port while the link is down
  // Feeds a datagram to the core; the fresh measurement, if it was one. Needs mutex_.
  std::optional<RigSample> onDatagram(const UdpSocket::Datagram& d, const std::uint8_t* buf,
                                      double t);
  void sendCommand(double t);  // and reports a lost link; needs mutex_
  void applyPending();
  void publish(const RigSample& s, const ros::Time& now);
  void publishRaw(const RigSample& s, const ros::Time& stamp);

  // Callbacks.
  void onSteering(const trailer_msgs::SteeringCommand::ConstPtr& msg);
  bool onArm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool onDisarm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool onEstop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool onResetEstop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  void onReconfigure(rig_driver::DriverReconfigureConfig& c, uint32_t level);

  // ~calibrate: zeroes the angle sensors (and the encoder with ~calibrate_y) from the readings of
  // ~calibration_duration seconds, applies the offsets and writes them to ~calibration_file.
  bool onCalibrate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool startCalibration(std_srvs::Trigger::Response& res);  // false: refused (armed)
  ZeroCalibrator::Result finishCalibration();               // applied to the core when ok
  void storeCalibration(const ZeroCalibrator::Result& r, std_srvs::Trigger::Response& res);

  // Diagnostics ("rig link").
  struct PeriodStats {  // since the previous diagnostics update
    double rate = 0.0;  // measurements [Hz]
    double recent_loss = 0.0;
    bool auth_failing = false;
    double lat_med = 0.0, lat_p99 = 0.0, lat_max = 0.0;  // round trip [s]
  };
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st);
  PeriodStats periodStats();  // and starts the next period; needs mutex_
  void diagnoseSummary(diagnostic_updater::DiagnosticStatusWrapper& st, const PeriodStats& ps);
  void diagnoseDetails(diagnostic_updater::DiagnosticStatusWrapper& st, const PeriodStats& ps);

  ros::NodeHandle nh_, pnh_;
  DriverNodeParams p_;
  std::mutex mutex_;  // guards core_, calibrator_, calibrating_
  RigDriverCore core_;
  UdpSocket socket_;
  ClockMapper clock_;  // I/O thread only
  trailer_dynamics::StateOutputs outputs_;
  diagnostic_updater::Updater updater_;
  ros::Publisher raw_pub_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer srv_arm_, srv_disarm_, srv_estop_, srv_reset_, srv_cal_;
  ros::WallTimer diag_timer_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<rig_driver::DriverReconfigureConfig>> reconfigure_;
  std::mutex pending_mutex_;
  std::optional<CommandLimits> pending_limits_;
  std::optional<SafetyConfig> pending_safety_;
  std::optional<ZeroCalibrator> calibrator_;
  bool calibrating_ = false;
  std::atomic<bool> stop_{false}, force_diag_{false};
  double last_diag_t_ = 0.0;
  std::uint64_t last_accepted_ = 0, last_lost_ = 0, last_auth_failures_ = 0;
  // I/O thread only.
  double last_send_ = 0.0, last_port_check_ = 0.0;
  bool link_was_up_ = false;
  std::thread io_;
};

}  // namespace rig_driver
