// The car-trailer steering controller under ROS: subscribes `state`
// (trailer_msgs/CarTrailerState, from the plant or the rig driver alike), runs the ControlLaw and
// publishes `steering_cmd` (trailer_msgs/SteeringCommand, state_stamp = stamp of the newest state
// used). Event mode answers every state message exactly once (lockstep); timer mode commands at
// ~control_rate. dynamic_reconfigure (cfg/Controller.cfg) hands validated settings to the loop,
// which applies them before the next state. Diagnostics on /diagnostics. The reference Y_ref(t)
// of the run is published latched on `reference_path` (nav_msgs/Path) at the first state. Used by
// the node (nodes/trailer_controller.cpp) and the nodelet (trailer_control/ControllerNodelet).
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <trailer_control/ControllerConfig.h>
#include <trailer_msgs/CarTrailerState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <boost/thread/recursive_mutex.hpp>
#include <memory>
#include <mutex>
#include <optional>

#include "trailer_control/control_law.h"
#include "trailer_control/controller_params.h"

namespace trailer_control {

class ControllerNode {
 public:
  // Throws sim_core::ParamError on bad parameters (the caller reports it and exits 2).
  ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onState(const trailer_msgs::CarTrailerState::ConstPtr& msg);
  void onControlTimer(const ros::TimerEvent&);
  void onWatchdog(const ros::TimerEvent&);
  void onReconfigure(ControllerConfig& c, uint32_t level);
  void applyPending();  // at a step boundary, with mutex_ held
  void publish(double delta, const ros::Time& state_stamp, double tau_effective,
               const ros::WallTime& received);  // with mutex_ held
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st);
  void publishReference(const trailer_msgs::CarTrailerState& first);  // with mutex_ held

  ros::NodeHandle nh_, pnh_;
  ControllerParams params_;
  std::unique_ptr<ControlLaw> law_;
  ros::Publisher cmd_pub_, reference_pub_;
  ros::Subscriber state_sub_;
  ros::Timer control_timer_, watchdog_;
  diagnostic_updater::Updater updater_;
  std::unique_ptr<dynamic_reconfigure::Server<ControllerConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;

  std::mutex mutex_;  // guards everything below and law_
  std::optional<ControlSettings> pending_;
  ControlSettings accepted_;  // newest accepted reconfigure settings
  bool have_state_ = false;
  ros::Time origin_;        // stamp of the first state: controller time 0
  ros::Time last_stamp_;    // stamp of the newest state used
  ros::Time last_receipt_;  // ROS time the newest valid state arrived
  ros::Time start_time_;    // ROS time the node started
  bool stale_ = false;
  long stale_events_ = 0, dropped_non_finite_ = 0, time_jumps_ = 0, duplicates_ = 0;
  long commands_ = 0, refused_reconfigures_ = 0;
  sim_core::DelayBuffer::Status last_status_ = sim_core::DelayBuffer::Status::kEmpty;
  ControlOutput last_out_;
  // Statistics since the last diagnostics update.
  struct Window {
    long n = 0;
    double transport_sum = 0, transport_max = 0;  // command time - state stamp [s]
    double total_sum = 0, total_max = 0;          // + tau_effective [s]
    double period_sum = 0, period_max = 0;        // between commands (ROS time) [s]
    long periods = 0;
    double compute_sum = 0, compute_max = 0;  // receipt -> publish (wall) [s]
    long fallbacks = 0, limited = 0;
  } win_;
  ros::Time last_command_time_;
  bool have_command_ = false;
};

}  // namespace trailer_control
