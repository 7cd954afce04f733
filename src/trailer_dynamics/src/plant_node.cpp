#include "trailer_dynamics/plant_node.h"

#include <trailer_msgs/CarTrailerState.h>

#include <cmath>

#include "sim_ros/ros_params.h"
#include "trailer_dynamics/urdf_geometry.h"

namespace trailer_dynamics {

using namespace trailer_model;  // the model's names (CarTrailerSimulator, State, kPsi2, ...)

PlantNode::PlantNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  cfg_ = plantConfigFromMap(sim_ros::loadParamMap<PlantReconfigureConfig>(pnh_));
  if (cfg_.use_robot_description) {
    std::string urdf;
    if (!nh_.getParam("robot_description", urdf)) {
      throw sim_core::ParamError(
          "robot_description",
          "use_robot_description is true but parameter 'robot_description' is not "
          "set (load the URDF of trailer_description)");
    }
    cfg_.vehicle = geometryFromUrdf(urdf, cfg_.vehicle);
  }
  sim_ = std::make_unique<CarTrailerSimulator>(cfg_.vehicle, cfg_.sim);
  sim_->reset(cfg_.initial, 0.0);

  outputs_ = std::make_unique<StateOutputs>(nh_);
  reset_srv_ = pnh_.advertiseService("reset", &PlantNode::onReset, this);
  pause_srv_ = pnh_.advertiseService("pause", &PlantNode::onPause, this);

  sim_ros::SimLoop::Options o;
  o.dt = cfg_.sim.dt;
  o.publish_every = cfg_.publish_every;
  o.real_time_factor = cfg_.real_time_factor;
  o.lockstep = cfg_.lockstep;
  o.lockstep_timeout = cfg_.lockstep_timeout;
  o.duration = cfg_.duration;
  o.paused = cfg_.start_paused;
  sim_ros::SimLoop::Hooks h;
  h.at_boundary = [this] { applyPending(); };
  h.publish = [this](const ros::Time& t) { publish(t); };
  h.step = [this](const ros::Time& t) { step(t); };
  h.finished = [this] {
    ROS_INFO("trailer_plant: duration %.3f s reached after %ld steps; stopping", cfg_.duration,
             sim_->steps());
    finished_ = true;
  };
  loop_ = std::make_unique<sim_ros::SimLoop>(nh_, o, h);
  cmd_sub_ = loop_->subscribeCommand(nh_, "steering_cmd", &PlantNode::onCommand, this);

  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<PlantReconfigureConfig>>(
      reconfigure_mutex_, pnh_);
  PlantReconfigureConfig seed;
  seed.V = cfg_.sim.V;
  seed.C_F = cfg_.vehicle.C_F;
  seed.C_R = cfg_.vehicle.C_R;
  seed.C_T = cfg_.vehicle.C_T;
  seed.real_time_factor = cfg_.real_time_factor;
  reconfigure_->updateConfig(seed);
  reconfigure_->setCallback(
      [this](PlantReconfigureConfig& c, uint32_t level) { onReconfigure(c, level); });
  ROS_INFO("trailer_plant: V = %.3f m/s, dt = %.4f s, lockstep %s, %s", cfg_.sim.V, cfg_.sim.dt,
           cfg_.lockstep ? "on" : "off",
           loop_->simTime() ? "sim time (owns /clock)" : "wall clock");
}

PlantNode::~PlantNode() {
  if (loop_) loop_->stop();
}

void PlantNode::start() { loop_->start(0.0); }

void PlantNode::onCommand(const trailer_msgs::SteeringCommand::ConstPtr& msg) {
  if (!std::isfinite(msg->steering_angle)) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++rejected_commands_;
    }
    ROS_WARN_THROTTLE(1.0,
                      "trailer_plant: rejected a steering command that is not finite (%f); "
                      "keeping the last valid one (%ld rejected so far)",
                      msg->steering_angle, rejected_commands_);
    loop_->notifyCommand(msg->state_stamp);  // answered, even if rejected: lockstep goes on
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command_ = msg->steering_angle;
    command_time_ = loop_->now().toSec();
    stale_reported_ = false;
  }
  loop_->notifyCommand(msg->state_stamp);
}

bool PlantNode::onReset(trailer_msgs::SetState::Request& req,
                        trailer_msgs::SetState::Response& res) {
  const trailer_msgs::CarTrailerState& s = req.state;
  const std::optional<State> x = toModelState(s);
  if (!x) {
    res.success = false;
    res.message = "reset refused: the state has a value that is not finite";
    return true;
  }
  if (std::abs(s.psi2) >= cfg_.sim.jackknife_limit) {
    res.success = false;
    res.message = "reset refused: |psi2| must be below the jackknife limit " +
                  std::to_string(cfg_.sim.jackknife_limit) + " rad";
    return true;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  pending_reset_ = *x;
  pending_reset_delta_ = s.delta;
  res.success = true;
  res.message = "reset at the next step boundary; time restarts at 0";
  return true;
}

bool PlantNode::onPause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
  loop_->setPaused(req.data);
  res.success = true;
  res.message = req.data ? "paused" : "running";
  return true;
}

void PlantNode::onReconfigure(PlantReconfigureConfig& c, uint32_t) {
  if (!std::isfinite(c.V) || std::abs(c.V) < 0.01) {
    ROS_WARN(
        "trailer_plant: reconfigure V = %f refused: |V| must be >= 0.01 m/s (the model is "
        "singular at V = 0); keeping V = %f",
        c.V, cfg_.sim.V);
    c.V = cfg_.sim.V;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  pending_reconfigure_ = c;
}

void PlantNode::applyPending() {
  std::optional<PlantReconfigureConfig> rc;
  std::optional<State> reset;
  double reset_delta = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rc.swap(pending_reconfigure_);
    reset.swap(pending_reset_);
    reset_delta = pending_reset_delta_;
  }
  if (rc) {
    try {
      SimulatorSettings s = cfg_.sim;
      s.V = rc->V;
      CarTrailerParams p = cfg_.vehicle;
      p.C_F = rc->C_F;
      p.C_R = rc->C_R;
      p.C_T = rc->C_T;
      sim_->setSettings(s);
      sim_->setParams(p);
      cfg_.sim = s;
      cfg_.vehicle = p;
      cfg_.real_time_factor = rc->real_time_factor;
      loop_->setRealTimeFactor(rc->real_time_factor);
    } catch (const sim_core::ParamError& e) {
      ROS_WARN("trailer_plant: reconfigure refused: %s", e.what());
    }
  }
  if (reset) {
    sim_->reset(*reset, 0.0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      command_ = reset_delta;
      command_time_ = 0.0;
    }
    jackknife_reported_ = false;
    loop_->restartAt(0.0);
  }
}

void PlantNode::publish(const ros::Time& t) {
  const State& x = sim_->state();
  trailer_msgs::CarTrailerState s;
  s.header.stamp = t;
  s.header.frame_id = "odom";
  s.X = x[kX];
  s.Y = x[kY];
  s.psi1 = x[kPsi1];
  s.psi2 = x[kPsi2];
  s.sigma1 = x[kSigma1];
  s.sigma2 = x[kSigma2];
  s.sigma3 = x[kSigma3];
  s.delta = sim_->appliedSteering();
  s.V = cfg_.sim.V;
  s.jackknifed = sim_->jackknifed();
  outputs_->publish(s);
}

void PlantNode::step(const ros::Time& t) {
  double delta;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t.toSec() - command_time_ > cfg_.command_timeout) {
      if (!stale_reported_ && command_time_ > -1e299) {
        ROS_WARN("trailer_plant: no steering command for %.3f s (command_timeout); steering 0",
                 cfg_.command_timeout);
      }
      stale_reported_ = true;
      command_ = 0.0;
    }
    delta = command_;
  }
  if (sim_->step(delta) && !jackknife_reported_) {
    jackknife_reported_ = true;
    ROS_WARN("trailer_plant: JACKKNIFE at t = %.3f s: |psi2| = %.3f rad beyond the limit %.3f rad",
             sim_->time(), std::abs(sim_->state()[kPsi2]), cfg_.sim.jackknife_limit);
  }
}

}  // namespace trailer_dynamics
