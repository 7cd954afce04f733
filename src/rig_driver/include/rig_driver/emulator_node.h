// rig_emulator node: the ROS side of the emulated rig. The rig itself is the rig_rt program
// (--hal sim, its own process, rig_driver's emulator.launch starts it): one implementation of
// the rig's behaviour. This node forwards the emulator's services and fault settings to
// rig_rt's control socket and publishes its telemetry:
//   ~truth (trailer_msgs/CarTrailerState, delta = the servo's actual position), ~servo_target
//   (std_msgs/Float64 [rad]), ~armed (std_msgs/Bool: the PC's arm flag as the rig holds it);
//   services ~link_drop, ~estop_button (std_srvs/SetBool), ~reset (trailer_msgs/SetState);
//   dynamic_reconfigure: fault injection (seeded with ~fault/*, ~command_fault/*).
//   ~rig_port: the rig's UDP port, read from ~port_file when given.
// A restarted rig_rt is found again (hello) and gets the fault settings again.
// Its main is nodes/rig_emulator.cpp.
#pragma once

#include <ros/ros.h>

#include <memory>

namespace rig_driver {

class EmulatorNode {
 public:
  // Throws sim_core::ParamError on bad parameters and std::runtime_error when rig_rt does not
  // answer on its control socket within ~connect_timeout.
  EmulatorNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~EmulatorNode();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rig_driver
