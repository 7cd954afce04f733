// Plant node of paper 003: the bicycle model with PAC2002 (or linear) tyres and the yaw moment of
// the stability controller, driven by sim_ros::SimLoop (owns /clock with use_sim_time,
// pacing, lockstep). Publishes vsc/state (trailer_msgs/VehicleState), vsc/odom and the tf
// odom -> vsc_base_link; subscribes vsc/yaw_moment (trailer_msgs/YawMoment), vsc/steer and
// vsc/speed (std_msgs/Float64, the driver); dynamic_reconfigure for u, delta, pacing; services
// ~pause (std_srvs/SetBool, true = hold) and ~reset (std_srvs/Trigger: time restarts at 0 from
// the start state for the current delta and u, the perturbation armed again).
// Its main is nodes/vsc_plant.cpp.
#pragma once

#include <ros/ros.h>

#include <memory>

namespace vsc_delay {

class PlantNode {
 public:
  // Throws sim_core::ParamError on bad parameters.
  PlantNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~PlantNode();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsc_delay
