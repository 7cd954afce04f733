#include "trailer_dynamics/state_outputs.h"

#include <cmath>

namespace trailer_dynamics {

using namespace trailer_model;  // the model's names (State, kPsi2, ...)

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

nav_msgs::Odometry toOdometry(const trailer_msgs::CarTrailerState& s,
                              const std::string& child_frame) {
  nav_msgs::Odometry o;
  o.header = s.header;
  o.child_frame_id = child_frame;
  o.pose.pose.position.x = s.X;
  o.pose.pose.position.y = s.Y;
  o.pose.pose.orientation = yawQuaternion(s.psi1);
  o.twist.twist.linear.x = s.V;
  o.twist.twist.linear.y = s.sigma1;
  o.twist.twist.angular.z = s.sigma2;
  return o;
}

sensor_msgs::JointState toJointState(const trailer_msgs::CarTrailerState& s) {
  sensor_msgs::JointState j;
  j.header.stamp = s.header.stamp;
  j.name = {"hitch_joint", "front_left_steer_joint", "front_right_steer_joint"};
  j.position = {s.psi2, s.delta, s.delta};
  j.velocity = {s.sigma3 - s.sigma2, 0.0, 0.0};
  return j;
}

geometry_msgs::TransformStamped toTransform(const trailer_msgs::CarTrailerState& s,
                                            const std::string& child_frame) {
  geometry_msgs::TransformStamped tf;
  tf.header = s.header;
  tf.child_frame_id = child_frame;
  tf.transform.translation.x = s.X;
  tf.transform.translation.y = s.Y;
  tf.transform.rotation = yawQuaternion(s.psi1);
  return tf;
}

std::optional<State> toModelState(const trailer_msgs::CarTrailerState& s) {
  State x;
  x << s.X, s.Y, s.psi1, s.psi2, s.sigma1, s.sigma2, s.sigma3;
  if (!x.allFinite() || !std::isfinite(s.delta)) return std::nullopt;
  return x;
}

StateOutputs::StateOutputs(ros::NodeHandle& nh, const std::string& child_frame, bool publish_tf)
    : child_frame_(child_frame), publish_tf_(publish_tf) {
  // A deep queue [messages]: a recorder or observer outside the lockstep loop must not lose
  // states when the plant runs faster than it can read, also on a loaded machine (1000 lost
  // 14 000 states of a lockstep run at load 12). 100 000 states are 100 s of sim at 1 kHz,
  // about 12 MB per subscriber that falls that far behind.
  state_pub_ = nh.advertise<trailer_msgs::CarTrailerState>("state", 100000);
  odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
  joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
}

void StateOutputs::publish(const trailer_msgs::CarTrailerState& s) {
  state_pub_.publish(s);
  if (odom_pub_.getNumSubscribers() > 0) odom_pub_.publish(toOdometry(s, child_frame_));
  if (joint_pub_.getNumSubscribers() > 0) joint_pub_.publish(toJointState(s));
  if (publish_tf_) tf_.sendTransform(toTransform(s, child_frame_));
}

}  // namespace trailer_dynamics
