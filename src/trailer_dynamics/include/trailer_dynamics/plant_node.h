// The car-trailer plant under ROS: loads and validates its parameters, integrates the model in a
// SimLoop, subscribes the steering command and publishes state, odometry, joint states and tf.
// Used by the node (nodes/trailer_plant.cpp) and the nodelet (PlantNodelet).
#pragma once

#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <trailer_dynamics/PlantReconfigureConfig.h>
#include <trailer_msgs/SetState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <boost/thread/recursive_mutex.hpp>
#include <memory>
#include <mutex>
#include <optional>

#include "sim_ros/sim_loop.h"
#include "trailer_dynamics/plant_config.h"
#include "trailer_dynamics/state_outputs.h"
#include "trailer_model/car_trailer_simulator.h"

namespace trailer_dynamics {

class PlantNode {
 public:
  // Throws ParamError on bad parameters (the caller reports it and exits non-zero).
  PlantNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~PlantNode();

  void start();
  bool finished() const { return finished_; }

 private:
  void onCommand(const trailer_msgs::SteeringCommand::ConstPtr& msg);
  bool onReset(trailer_msgs::SetState::Request& req, trailer_msgs::SetState::Response& res);
  bool onPause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);
  void onReconfigure(PlantReconfigureConfig& config, uint32_t level);
  void applyPending();               // at a step boundary
  void publish(const ros::Time& t);  // outputs of the state at t
  void step(const ros::Time& t);

  ros::NodeHandle nh_, pnh_;
  PlantConfig cfg_;
  std::unique_ptr<trailer_model::CarTrailerSimulator> sim_;
  std::unique_ptr<sim_ros::SimLoop> loop_;
  std::unique_ptr<StateOutputs> outputs_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer reset_srv_, pause_srv_;
  std::unique_ptr<dynamic_reconfigure::Server<PlantReconfigureConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;

  std::mutex mutex_;      // guards the fields below (written by callbacks, read by the loop)
  double command_ = 0.0;  // newest valid steering command [rad]
  double command_time_ = -1e300;  // sim time the newest valid command arrived [s]
  long rejected_commands_ = 0;
  std::optional<PlantReconfigureConfig> pending_reconfigure_;
  std::optional<trailer_model::State> pending_reset_;
  double pending_reset_delta_ = 0.0;
  bool stale_reported_ = false;
  bool jackknife_reported_ = false;
  std::atomic<bool> finished_{false};
};

}  // namespace trailer_dynamics
