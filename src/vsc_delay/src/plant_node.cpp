// The PlantNode class (see vsc_delay/plant_node.h).
#include "vsc_delay/plant_node.h"

#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>
#include <trailer_msgs/VehicleState.h>
#include <trailer_msgs/YawMoment.h>
#include <vsc_delay/VscPlantConfig.h>

#include <boost/thread/recursive_mutex.hpp>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "sim_core/param_map.h"
#include "sim_ros/ros_params.h"
#include "sim_ros/sim_loop.h"
#include "vsc_delay/vsc_plant.h"

namespace vsc_delay {

class PlantNode::Impl {
 public:
  Impl(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
    const sim_core::ParamMap map = sim_ros::loadParamMap<VscPlantConfig>(pnh_);
    params_ = VscParams::fromParams(map);
    cfg_ = PlantSettings::fromParams(map);
    sim_core::rejectUnknownKeys(map);
    plant_ = std::make_unique<VscPlant>(params_, cfg_.tyre);
    delta_ = cfg_.delta;
    u_ = cfg_.u;
    plant_->reset(startState(), 0.0);

    // A deep queue: a recorder must not lose states when the plant runs faster than real time.
    state_pub_ = nh_.advertise<trailer_msgs::VehicleState>("vsc/state", 1000);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("vsc/odom", 50);
    steer_sub_ = nh_.subscribe("vsc/steer", 10, &Impl::onSteer, this);
    speed_sub_ = nh_.subscribe("vsc/speed", 10, &Impl::onSpeed, this);

    sim_ros::SimLoop::Options o;
    o.dt = cfg_.dt;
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
      ROS_INFO("vsc_plant: duration %.3f s reached; stopping", cfg_.duration);
      ros::shutdown();
    };
    loop_ = std::make_unique<sim_ros::SimLoop>(nh_, o, h);
    mz_sub_ = loop_->subscribeCommand(nh_, "vsc/yaw_moment", &Impl::onYawMoment, this);
    pause_srv_ = pnh_.advertiseService("pause", &Impl::onPause, this);
    reset_srv_ = pnh_.advertiseService("reset", &Impl::onReset, this);

    reconfigure_ =
        std::make_unique<dynamic_reconfigure::Server<VscPlantConfig>>(reconfigure_mutex_, pnh_);
    VscPlantConfig seed;
    seed.u = u_;
    seed.delta = delta_;
    seed.real_time_factor = cfg_.real_time_factor;
    reconfigure_->updateConfig(seed);
    reconfigure_->setCallback([this](VscPlantConfig& c, uint32_t) { onReconfigure(c); });
    ROS_INFO("vsc_plant: u = %.3f m/s, delta = %.4f rad, dt = %.4f s, %s tyres, lockstep %s", u_,
             delta_, cfg_.dt, cfg_.tyre == TyreKind::kPac2002 ? "PAC2002" : "linear",
             cfg_.lockstep ? "on" : "off");
    loop_->start(0.0);
  }
  ~Impl() {
    if (loop_) loop_->stop();
  }

 private:
  struct Pending {
    std::optional<double> u, delta, rtf;
    bool reset = false;
  };

  // The state a run starts from: the desired equilibrium for the current delta and u
  // (start_at_equilibrium) or initial/v, initial/r.
  Eigen::Vector2d startState() const {
    if (!cfg_.start_at_equilibrium) return Eigen::Vector2d(cfg_.initial_v, cfg_.initial_r);
    const Equilibrium e = desiredEquilibrium(plant_->model(), delta_, u_);
    ROS_INFO("vsc_plant: starting at the equilibrium v0 = %.6f m/s, r0 = %.6f rad/s (%s)", e.v, e.r,
             e.type.c_str());
    return Eigen::Vector2d(e.v, e.r);
  }

  bool onPause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    loop_->setPaused(req.data);
    res.success = true;
    res.message = req.data ? "paused" : "running";
    return true;
  }
  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> l(mutex_);
    pending_.reset = true;
    res.success = true;
    res.message = "reset at the next step boundary; time restarts at 0";
    return true;
  }

  void onYawMoment(const trailer_msgs::YawMoment::ConstPtr& m) {
    {
      std::lock_guard<std::mutex> l(mutex_);
      if (!std::isfinite(m->M_z)) {
        ++rejected_;
        ROS_WARN_THROTTLE(1.0, "vsc_plant: non-finite yaw moment rejected (%ld so far)", rejected_);
      } else {
        Mz_cmd_ = m->M_z;
        cmd_time_ = plant_->t();
        have_cmd_ = true;
      }
    }
    loop_->notifyCommand(m->state_stamp);  // answered, even if rejected: lockstep goes on
  }
  void onSteer(const std_msgs::Float64::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mutex_);
    if (!std::isfinite(m->data) || std::abs(m->data) >= 1.0) {
      ROS_WARN_THROTTLE(1.0, "vsc_plant: steering %.3f rejected; allowed: finite, |delta| < 1 rad",
                        m->data);
      return;
    }
    pending_.delta = m->data;
  }
  void onSpeed(const std_msgs::Float64::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mutex_);
    if (!std::isfinite(m->data) || !(m->data > 0.0) || m->data > 100.0) {
      ROS_WARN_THROTTLE(1.0, "vsc_plant: speed %.3f rejected; allowed: (0, 100] m/s", m->data);
      return;
    }
    pending_.u = m->data;
  }
  void onReconfigure(VscPlantConfig& c) {
    std::lock_guard<std::mutex> l(mutex_);
    if (first_reconfigure_) {  // the server's own first call echoes the seed
      first_reconfigure_ = false;
      return;
    }
    pending_.u = c.u;
    pending_.delta = c.delta;
    pending_.rtf = c.real_time_factor;
  }
  void applyPending() {
    std::lock_guard<std::mutex> l(mutex_);
    if (pending_.u) u_ = *pending_.u;
    if (pending_.delta) delta_ = *pending_.delta;
    if (pending_.rtf) loop_->setRealTimeFactor(*pending_.rtf);
    if (pending_.reset) {
      try {
        plant_->reset(startState(), 0.0);
        have_cmd_ = false;
        stale_ = false;
        perturbed_ = false;
        loop_->restartAt(0.0);
      } catch (const std::exception& e) {  // no equilibrium for the current delta, u
        ROS_ERROR("vsc_plant: reset refused: %s (delta = %.4f rad, u = %.3f m/s)", e.what(), delta_,
                  u_);
      }
    }
    pending_ = Pending();
    if (!perturbed_ && cfg_.perturb_time >= 0.0 &&
        plant_->t() >= cfg_.perturb_time - 0.5 * cfg_.dt) {
      plant_->setState(plant_->x() + Eigen::Vector2d(cfg_.perturb_dv, cfg_.perturb_dr));
      perturbed_ = true;
      ROS_INFO("vsc_plant: perturbation dv = %.4f m/s, dr = %.4f rad/s at t = %.4f s",
               cfg_.perturb_dv, cfg_.perturb_dr, plant_->t());
    }
  }
  double appliedMz() {  // with mutex_ held
    if (!have_cmd_) return 0.0;
    if (plant_->t() - cmd_time_ > cfg_.command_timeout) {
      if (!stale_)
        ROS_WARN("vsc_plant: no yaw moment for %.3f s: applying 0", cfg_.command_timeout);
      stale_ = true;
      return 0.0;
    }
    stale_ = false;
    return std::clamp(Mz_cmd_, -cfg_.yaw_moment_limit, cfg_.yaw_moment_limit);
  }
  void publish(const ros::Time& t) {
    std::lock_guard<std::mutex> l(mutex_);
    const Eigen::Vector2d x = plant_->x();
    const double Mz = appliedMz();
    trailer_msgs::VehicleState s;
    s.header.stamp = t;
    s.header.frame_id = "odom";
    s.v = x[0];
    s.r = x[1];
    s.beta = std::atan(x[0] / u_);
    s.a_y = plant_->lateralAcceleration(delta_, u_, Mz);
    s.delta = delta_;
    s.u = u_;
    s.M_z = Mz;
    state_pub_.publish(s);
    nav_msgs::Odometry od;
    od.header = s.header;
    od.child_frame_id = "vsc_base_link";
    od.pose.pose.position.x = plant_->X();
    od.pose.pose.position.y = plant_->Y();
    od.pose.pose.orientation.z = std::sin(0.5 * plant_->psi());
    od.pose.pose.orientation.w = std::cos(0.5 * plant_->psi());
    od.twist.twist.linear.x = u_;
    od.twist.twist.linear.y = x[0];
    od.twist.twist.angular.z = x[1];
    odom_pub_.publish(od);
    geometry_msgs::TransformStamped tf;
    tf.header = s.header;
    tf.child_frame_id = "vsc_base_link";
    tf.transform.translation.x = plant_->X();
    tf.transform.translation.y = plant_->Y();
    tf.transform.rotation = od.pose.pose.orientation;
    tf_.sendTransform(tf);
  }
  void step(const ros::Time&) {
    std::lock_guard<std::mutex> l(mutex_);
    plant_->step(cfg_.dt, delta_, u_, appliedMz());
    if (!plant_->x().allFinite()) {
      ROS_ERROR("vsc_plant: state became non-finite; resetting to the equilibrium");
      Eigen::Vector2d x = Eigen::Vector2d::Zero();  // straight running if there is none
      try {
        const Equilibrium e = desiredEquilibrium(plant_->model(), delta_, u_);
        x = Eigen::Vector2d(e.v, e.r);
      } catch (const std::exception& e) {
        ROS_ERROR("vsc_plant: %s; resetting to v = r = 0", e.what());
      }
      plant_->setState(x);
    }
  }

  ros::NodeHandle nh_, pnh_;
  VscParams params_;
  PlantSettings cfg_;
  std::unique_ptr<VscPlant> plant_;
  ros::Publisher state_pub_, odom_pub_;
  std::unique_ptr<sim_ros::SimLoop> loop_;  // before mz_sub_: its queue outlives it
  ros::Subscriber mz_sub_, steer_sub_, speed_sub_;
  ros::ServiceServer pause_srv_, reset_srv_;
  tf2_ros::TransformBroadcaster tf_;
  std::unique_ptr<dynamic_reconfigure::Server<VscPlantConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;
  std::mutex mutex_;
  Pending pending_;
  bool first_reconfigure_ = true;
  double delta_ = 0.0, u_ = 15.0;
  double Mz_cmd_ = 0.0, cmd_time_ = 0.0;
  bool have_cmd_ = false, stale_ = false, perturbed_ = false;
  long rejected_ = 0;
};

PlantNode::PlantNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : impl_(std::make_unique<Impl>(nh, pnh)) {}

PlantNode::~PlantNode() = default;

}  // namespace vsc_delay
