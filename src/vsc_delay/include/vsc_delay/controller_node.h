// Delayed yaw-moment controller node of paper 003: eq. (7) with the gains scaled by I_z (eq. 19),
// the delay through the shared sim_core::DelayBuffer. Answers every vsc/state
// (trailer_msgs/VehicleState) once with vsc/yaw_moment (trailer_msgs/YawMoment, state_stamp =
// the state's stamp: lockstep key). Non-finite states are answered with the safe M_z = 0; a state
// after a gap longer than ~state_timeout, or with an older stamp (plant reset), restarts the
// history. dynamic_reconfigure: enable, k_v, k_r, tau, equilibrium_auto, v0, r0.
// Its main is nodes/vsc_controller.cpp.
#pragma once

#include <ros/ros.h>

#include <memory>

namespace vsc_delay {

class ControllerNode {
 public:
  // Throws sim_core::ParamError on bad parameters.
  ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~ControllerNode();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsc_delay
