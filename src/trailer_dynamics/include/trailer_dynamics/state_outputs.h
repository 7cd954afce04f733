// The outputs every car-trailer state source publishes (the simulation plant and the rig
// driver alike): `state`, `odom`, `joint_states` and tf odom -> base_link. One place, so the
// controller, robot_state_publisher and rviz see the same thing from either source.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/transform_broadcaster.h>
#include <trailer_msgs/CarTrailerState.h>

#include <optional>
#include <string>

#include "trailer_model/car_trailer_model.h"

namespace trailer_dynamics {

geometry_msgs::Quaternion yawQuaternion(double yaw);  // yaw [rad] about z

// Pose of the car (child_frame, at C1) in the state's frame; twist in the car frame.
nav_msgs::Odometry toOdometry(const trailer_msgs::CarTrailerState& s,
                              const std::string& child_frame = "base_link");
// hitch_joint = psi2, front_left/right_steer_joint = delta.
sensor_msgs::JointState toJointState(const trailer_msgs::CarTrailerState& s);
geometry_msgs::TransformStamped toTransform(const trailer_msgs::CarTrailerState& s,
                                            const std::string& child_frame = "base_link");
// The model state (X, Y, psi1, psi2, sigma1..3) of a message, as a reset takes it; nullopt when
// any of those or delta is not finite.
std::optional<trailer_model::State> toModelState(const trailer_msgs::CarTrailerState& s);

class StateOutputs {
 public:
  StateOutputs(ros::NodeHandle& nh, const std::string& child_frame = "base_link",
               bool publish_tf = true);

  // Publishes the state; odometry and joint states only when someone listens; tf if enabled.
  void publish(const trailer_msgs::CarTrailerState& s);

 private:
  std::string child_frame_;
  bool publish_tf_;
  ros::Publisher state_pub_, odom_pub_, joint_pub_;
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace trailer_dynamics
