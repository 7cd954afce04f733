#include "trailer_control/controller_node.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim_ros/ros_params.h"

namespace trailer_control {

namespace {

ControllerConfig toConfig(const ControlSettings& s) {
  ControllerConfig c;
  c.enable = s.enable;
  c.P_Y = s.P_Y;
  c.P_psi1 = s.P_psi1;
  c.P_psi2 = s.P_psi2;
  c.tau = s.tau;
  c.T_f = s.T_f;
  c.T_s = s.T_s;
  c.steering_limit = s.steering_limit;
  c.steering_rate_limit = s.steering_rate_limit;
  c.interpolation = s.interpolation == sim_core::DelayBuffer::Interpolation::kLinear ? 0 : 1;
  return c;
}

ControlSettings fromConfig(const ControllerConfig& c) {
  ControlSettings s;
  s.enable = c.enable;
  s.P_Y = c.P_Y;
  s.P_psi1 = c.P_psi1;
  s.P_psi2 = c.P_psi2;
  s.tau = c.tau;
  s.T_f = c.T_f;
  s.T_s = c.T_s;
  s.steering_limit = c.steering_limit;
  s.steering_rate_limit = c.steering_rate_limit;
  s.interpolation = c.interpolation == 1 ? sim_core::DelayBuffer::Interpolation::kZeroOrderHold
                                         : sim_core::DelayBuffer::Interpolation::kLinear;
  return s;
}

// Controller times [s] at which the reference is sampled: t = 0 and, for a lane change, 200
// steps over [start, start + duration] (those after 0); the reference is constant elsewhere.
std::vector<double> referenceTimes(const ReferencePath& ref) {
  std::vector<double> t{0.0};
  if (ref.kind != ReferencePath::Kind::kLaneChange) return t;
  const int steps = 200;
  for (int i = 0; i <= steps; ++i) {
    const double ti = ref.start + ref.duration * i / steps;
    if (ti > t.back()) t.push_back(ti);
  }
  return t;
}

bool finiteState(const trailer_msgs::CarTrailerState& m) {
  return std::isfinite(m.Y) && std::isfinite(m.psi1) && std::isfinite(m.psi2);
}

}  // namespace

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), updater_(nh, pnh, pnh.getNamespace()) {
  params_ = controllerParamsFromMap(sim_ros::loadParamMap<ControllerConfig>(pnh_));
  law_ = std::make_unique<ControlLaw>(params_.settings, params_.tau_max, params_.min_state_period,
                                      params_.reference);
  accepted_ = params_.settings;
  start_time_ = ros::Time::now();

  cmd_pub_ = nh_.advertise<trailer_msgs::SteeringCommand>("steering_cmd", 10);
  reference_pub_ = nh_.advertise<nav_msgs::Path>("reference_path", 1, true);
  state_sub_ = nh_.subscribe("state", 100, &ControllerNode::onState, this,
                             ros::TransportHints().tcpNoDelay());
  if (params_.mode == ControllerParams::Mode::kTimer) {
    control_timer_ = nh_.createTimer(ros::Duration(1.0 / params_.control_rate),
                                     &ControllerNode::onControlTimer, this);
  }
  watchdog_ = nh_.createTimer(ros::Duration(std::min(0.1, params_.state_timeout / 4.0)),
                              &ControllerNode::onWatchdog, this);

  updater_.setHardwareID("trailer_controller");
  updater_.add("control loop", this, &ControllerNode::diagnose);

  reconfigure_ =
      std::make_unique<dynamic_reconfigure::Server<ControllerConfig>>(reconfigure_mutex_, pnh_);
  reconfigure_->updateConfig(toConfig(params_.settings));  // seeded with the loaded values
  reconfigure_->setCallback(
      [this](ControllerConfig& c, uint32_t level) { onReconfigure(c, level); });

  const ControlSettings& s = params_.settings;
  ROS_INFO(
      "trailer_controller: P_Y = %g rad/m, P_psi1 = %g, P_psi2 = %g, tau = %g s (tau_max %g s), "
      "T_f = %g s, T_s = %g s, limits %g rad, %g rad/s, %s mode, reference %s",
      s.P_Y, s.P_psi1, s.P_psi2, s.tau, params_.tau_max, s.T_f, s.T_s, s.steering_limit,
      s.steering_rate_limit, params_.mode == ControllerParams::Mode::kEvent ? "event" : "timer",
      params_.reference.kind == ReferencePath::Kind::kStraight ? "straight" : "lane change");
}

void ControllerNode::onReconfigure(ControllerConfig& c, uint32_t) {
  ControlSettings s = fromConfig(c);
  try {
    validate(s, params_.tau_max);
  } catch (const sim_core::ParamError& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++refused_reconfigures_;
    ROS_ERROR("trailer_controller: reconfigure refused, settings unchanged: %s", e.what());
    c = toConfig(accepted_);  // the server answers with the settings that stay in force
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  accepted_ = s;
  pending_ = s;
}

void ControllerNode::applyPending() {
  if (!pending_) return;
  try {
    law_->setSettings(*pending_);
    ROS_INFO(
        "trailer_controller: settings applied at t = %.4f s: P_Y = %g, P_psi1 = %g, "
        "P_psi2 = %g, tau = %g s, T_f = %g s, T_s = %g s, %s",
        (last_stamp_ - origin_).toSec(), pending_->P_Y, pending_->P_psi1, pending_->P_psi2,
        pending_->tau, pending_->T_f, pending_->T_s,
        pending_->enable ? "enabled" : "DISABLED (zero steering)");
  } catch (const sim_core::ParamError& e) {  // validated before; kept as a guard
    ROS_ERROR("trailer_controller: settings refused: %s", e.what());
  }
  pending_.reset();
}

void ControllerNode::onState(const trailer_msgs::CarTrailerState::ConstPtr& msg) {
  const ros::WallTime received = ros::WallTime::now();
  const ros::Time now = ros::Time::now();
  std::lock_guard<std::mutex> lock(mutex_);
  applyPending();
  if (!finiteState(*msg)) {
    ++dropped_non_finite_;
    ROS_WARN_THROTTLE(1.0,
                      "trailer_controller: dropped a state with a non-finite value (Y = %f, "
                      "psi1 = %f, psi2 = %f); %ld dropped so far",
                      msg->Y, msg->psi1, msg->psi2, dropped_non_finite_);
    return;
  }
  const ros::Time stamp = msg->header.stamp;
  if (have_state_ && stamp == last_stamp_) {  // the same state again: the same answer
    ++duplicates_;
    if (params_.mode == ControllerParams::Mode::kEvent) {
      publish(law_->lastCommand(), stamp, last_out_.tau_effective, received);
    }
    return;
  }
  if (have_state_ && stamp < last_stamp_) {  // e.g. the plant was reset to time 0
    ++time_jumps_;
    ROS_WARN(
        "trailer_controller: state time jumped back from %.6f to %.6f s; restarting the "
        "controller (history, filter, reference time)",
        last_stamp_.toSec(), stamp.toSec());
    law_->reset();
    have_state_ = false;
  }
  if (!have_state_) {
    origin_ = stamp;
    have_state_ = true;
    publishReference(*msg);
  }
  const double t = (stamp - origin_).toSec();
  const Measurement m{msg->Y, msg->psi1, msg->psi2};
  if (!law_->addMeasurement(t, m)) {  // cannot happen after the checks above; kept as a guard
    ROS_WARN_THROTTLE(1.0, "trailer_controller: state at %.6f s not accepted", stamp.toSec());
    return;
  }
  last_stamp_ = stamp;
  last_receipt_ = now;
  if (stale_) {
    ROS_INFO("trailer_controller: states are fresh again; feedback resumes");
    stale_ = false;
  }
  if (params_.mode == ControllerParams::Mode::kEvent) {
    last_out_ = law_->compute(t);
    publish(last_out_.delta, stamp, last_out_.tau_effective, received);
  }
}

void ControllerNode::onControlTimer(const ros::TimerEvent&) {
  const ros::WallTime received = ros::WallTime::now();
  std::lock_guard<std::mutex> lock(mutex_);
  applyPending();
  if (!have_state_ || stale_) return;  // the watchdog commands zero
  const double t = (ros::Time::now() - origin_).toSec();
  last_out_ = law_->compute(t);
  publish(last_out_.delta, last_stamp_, last_out_.tau_effective, received);
}

void ControllerNode::onWatchdog(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time since = have_state_ ? last_receipt_ : start_time_;
    if ((now - since).toSec() > params_.state_timeout) {
      if (!stale_) {
        ++stale_events_;
        ROS_WARN(
            "trailer_controller: no fresh valid state for %.3f s (state_timeout); "
            "commanding zero steering",
            (now - since).toSec());
        law_->reset();  // old history must not steer when states come back
        stale_ = true;
      }
      publish(0.0, last_stamp_, 0.0, ros::WallTime::now());
    }
  }
  updater_.update();
}

void ControllerNode::publish(double delta, const ros::Time& state_stamp, double tau_effective,
                             const ros::WallTime& received) {
  trailer_msgs::SteeringCommandPtr cmd(new trailer_msgs::SteeringCommand);
  const ros::Time now = ros::Time::now();
  cmd->header.stamp = now;
  cmd->header.frame_id = "base_link";
  cmd->steering_angle = delta;
  cmd->state_stamp = state_stamp;
  cmd_pub_.publish(cmd);  // shared pointer: zero-copy to subscribers in the same process
  ++commands_;
  Window& w = win_;
  if (!stale_) {
    const double transport = (now - state_stamp).toSec(), total = transport + tau_effective;
    ++w.n;
    w.transport_sum += transport;
    w.transport_max = w.n == 1 ? transport : std::max(w.transport_max, transport);
    w.total_sum += total;
    w.total_max = w.n == 1 ? total : std::max(w.total_max, total);
    const double compute = (ros::WallTime::now() - received).toSec();
    w.compute_sum += compute;
    w.compute_max = std::max(w.compute_max, compute);
    if (last_out_.status == sim_core::DelayBuffer::Status::kFallbackOldest) ++w.fallbacks;
    if (last_out_.angle_limited || last_out_.rate_limited) ++w.limited;
  }
  if (have_command_) {
    const double period = (now - last_command_time_).toSec();
    ++w.periods;
    w.period_sum += period;
    w.period_max = std::max(w.period_max, period);
  }
  last_command_time_ = now;
  have_command_ = true;
}

// Pose i: controller time t_i (stamp origin + t_i) at (X_first + V t_i, Y_ref(t_i)), where the
// car is at t_i when it holds the speed V of the first state along the road.
void ControllerNode::publishReference(const trailer_msgs::CarTrailerState& first) {
  const ReferencePath& ref = law_->reference();
  nav_msgs::Path path;
  path.header.stamp = origin_;
  path.header.frame_id = first.header.frame_id.empty() ? "odom" : first.header.frame_id;
  for (const double t : referenceTimes(ref)) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = path.header.frame_id;
    p.header.stamp = origin_ + ros::Duration(t);
    p.pose.position.x = first.X + first.V * t;
    p.pose.position.y = ref.at(t);
    p.pose.orientation.w = 1.0;
    path.poses.push_back(p);
  }
  reference_pub_.publish(path);
}

void ControllerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ControlSettings& s = law_->settings();
  const Window& w = win_;
  if (stale_) {
    st.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
               have_state_ ? "no fresh state: commanding zero steering"
                           : "no state received yet: commanding zero steering");
  } else if (!s.enable) {
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "disabled: commanding zero steering");
  } else if (w.fallbacks > 0) {
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN,
               "delay history shorter than tau: oldest sample used (fallback)");
  } else {
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
  }
  st.add("configured tau [s]", s.tau);
  st.add("tau_max [s]", params_.tau_max);
  st.add("T_f [s]", s.T_f);
  st.add("T_s [s]", s.T_s);
  st.add("gains P_Y, P_psi1, P_psi2",
         std::to_string(s.P_Y) + ", " + std::to_string(s.P_psi1) + ", " + std::to_string(s.P_psi2));
  st.add("commands in window", w.n);
  if (w.n > 0) {
    st.add("measured transport delay mean [s]", w.transport_sum / w.n);
    st.add("measured transport delay max [s]", w.transport_max);
    st.add("measured total delay mean [s]", w.total_sum / w.n);
    st.add("measured total delay max [s]", w.total_max);
    st.add("compute time mean [s]", w.compute_sum / w.n);
    st.add("compute time max [s]", w.compute_max);
  }
  if (w.periods > 0) {
    st.add("loop period mean [s]", w.period_sum / w.periods);
    st.add("loop period max [s]", w.period_max);
  }
  st.add("last command [rad]", law_->lastCommand());
  st.add("delay buffer status", toString(last_out_.status));
  st.add("fallbacks in window", w.fallbacks);
  st.add("limited commands in window", w.limited);
  st.add("commands total", commands_);
  st.add("stale events", stale_events_);
  st.add("dropped non-finite states", dropped_non_finite_);
  st.add("duplicate states", duplicates_);
  st.add("time jumps back", time_jumps_);
  st.add("refused reconfigures", refused_reconfigures_);
  win_ = Window();
}

}  // namespace trailer_control
