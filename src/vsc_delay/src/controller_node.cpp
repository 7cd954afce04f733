// The ControllerNode class (see vsc_delay/controller_node.h).
#include "vsc_delay/controller_node.h"

#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <trailer_msgs/VehicleState.h>
#include <trailer_msgs/YawMoment.h>
#include <vsc_delay/VscControllerConfig.h>

#include <boost/thread/recursive_mutex.hpp>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "sim_core/param_map.h"
#include "sim_ros/ros_params.h"
#include "vsc_delay/vsc_plant.h"
#include "vsc_delay/yaw_moment_controller.h"

namespace vsc_delay {

using sim_core::checkedParam;
using sim_core::Range;

class ControllerNode::Impl {
 public:
  Impl(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
    const sim_core::ParamMap map = sim_ros::loadParamMap<VscControllerConfig>(pnh_);
    params_ = VscParams::fromParams(map);
    model_ = std::make_unique<BicycleModel>(params_, tyreKindFromParams(map));
    tau_max_ = checkedParam(map, "tau_max", Range{0.0, 10.0, true, false}, 2.0);
    const double dt_min = checkedParam(map, "dt_min", Range{0.0, 1.0, true, false}, 5e-4);
    state_timeout_ = checkedParam(map, "state_timeout", Range::positive(), 0.5);
    ctl_ = std::make_unique<YawMomentController>(params_.I_z, tau_max_, dt_min);
    ctl_->setSettings(ControllerSettings::fromParams(map, tau_max_));
    sim_core::rejectUnknownKeys(map);
    accepted_ = ctl_->settings();

    pub_ = nh_.advertise<trailer_msgs::YawMoment>("vsc/yaw_moment", 10);
    sub_ = nh_.subscribe("vsc/state", 10, &Impl::onState, this, ros::TransportHints().tcpNoDelay());

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<VscControllerConfig>>(
        reconfigure_mutex_, pnh_);
    VscControllerConfig seed;
    seed.enable = accepted_.enable;
    seed.k_v = accepted_.kv;
    seed.k_r = accepted_.kr;
    seed.tau = accepted_.tau;
    seed.equilibrium_auto = accepted_.auto_equilibrium;
    seed.v0 = accepted_.v0;
    seed.r0 = accepted_.r0;
    reconfigure_->updateConfig(seed);
    reconfigure_->setCallback([this](VscControllerConfig& c, uint32_t) { onReconfigure(c); });
    ROS_INFO("vsc_controller: k_v = %.4f, k_r = %.4f (K = I_z k), tau = %.4f s, equilibrium %s",
             accepted_.kv, accepted_.kr, accepted_.tau,
             accepted_.auto_equilibrium ? "auto" : "manual");
  }

 private:
  void onReconfigure(VscControllerConfig& c) {
    std::lock_guard<std::mutex> l(mutex_);
    ControllerSettings s = accepted_;
    s.enable = c.enable;
    s.kv = c.k_v;
    s.kr = c.k_r;
    s.tau = c.tau;
    s.auto_equilibrium = c.equilibrium_auto;
    s.v0 = c.v0;
    s.r0 = c.r0;
    try {
      s.validate(tau_max_);
      pending_ = s;
      accepted_ = s;
    } catch (const sim_core::ParamError& e) {
      ROS_WARN("vsc_controller: reconfigure refused: %s", e.what());
      c.k_v = accepted_.kv;
      c.k_r = accepted_.kr;
      c.tau = accepted_.tau;
      c.v0 = accepted_.v0;
      c.r0 = accepted_.r0;
    }
  }

  void answer(const ros::Time& state_stamp, double Mz) {
    trailer_msgs::YawMoment m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = "vsc_base_link";
    m.M_z = Mz;
    m.state_stamp = state_stamp;
    pub_.publish(m);
  }

  void onState(const trailer_msgs::VehicleState::ConstPtr& s) {
    std::lock_guard<std::mutex> l(mutex_);
    if (pending_) {  // step boundary: settings apply from this state on
      ctl_->setSettings(*pending_);
      pending_.reset();
    }
    if (!std::isfinite(s->v) || !std::isfinite(s->r) || !std::isfinite(s->delta) ||
        !std::isfinite(s->u) || !(s->u > 0.0)) {
      ++non_finite_;
      ROS_WARN_THROTTLE(
          1.0, "vsc_controller: invalid state (non-finite or u <= 0) answered with M_z = 0 (%ld)",
          non_finite_);
      answer(s->header.stamp, 0.0);
      return;
    }
    const double t = s->header.stamp.toSec();
    if (have_last_ && (t <= last_t_ || t - last_t_ > state_timeout_)) {
      ROS_WARN("vsc_controller: %s; restarting the delay history",
               t <= last_t_ ? "state stamp went back (plant reset)" : "states were stale");
      ctl_->reset();
    }
    have_last_ = true;
    last_t_ = t;
    if (ctl_->settings().auto_equilibrium &&
        (!have_eq_ || std::abs(s->delta - eq_delta_) > 1e-9 || std::abs(s->u - eq_u_) > 1e-9)) {
      try {
        const Equilibrium e = desiredEquilibrium(*model_, s->delta, s->u);
        ctl_->setEquilibrium(e.v, e.r);
        have_eq_ = true;
        ROS_INFO(
            "vsc_controller: desired state v0 = %.6f m/s, r0 = %.6f rad/s (%s) for delta = %.4f, u "
            "= %.3f",
            e.v, e.r, e.type.c_str(), s->delta, s->u);
      } catch (const std::exception& e) {
        ROS_WARN_THROTTLE(1.0, "vsc_controller: %s; commanding M_z = 0", e.what());
        have_eq_ = false;
        answer(s->header.stamp, 0.0);
        return;
      }
      eq_delta_ = s->delta;
      eq_u_ = s->u;
    }
    ctl_->push(t, s->v, s->r);
    const YawMomentController::Output o = ctl_->compute(t);
    answer(s->header.stamp, o.Mz);
  }

  ros::NodeHandle nh_, pnh_;
  VscParams params_;
  std::unique_ptr<BicycleModel> model_;
  std::unique_ptr<YawMomentController> ctl_;
  double tau_max_ = 2.0, state_timeout_ = 0.5;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  std::unique_ptr<dynamic_reconfigure::Server<VscControllerConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;
  std::mutex mutex_;
  ControllerSettings accepted_;
  std::optional<ControllerSettings> pending_;
  bool have_last_ = false, have_eq_ = false;
  double last_t_ = 0.0, eq_delta_ = 0.0, eq_u_ = 0.0;
  long non_finite_ = 0;
};

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : impl_(std::make_unique<Impl>(nh, pnh)) {}

ControllerNode::~ControllerNode() = default;

}  // namespace vsc_delay
