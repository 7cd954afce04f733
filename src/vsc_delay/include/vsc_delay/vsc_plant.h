// The simulated vehicle of paper 003 for the plant node: bicycle model (1)-(2) with the yaw moment,
// planar pose for odometry, RK4 steps with the inputs held over a step. No ROS; time passed in.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "sim_core/param_map.h"
#include "vsc_delay/bicycle_model.h"

namespace vsc_delay {

struct PlantSettings {
  TyreKind tyre = TyreKind::kPac2002;
  double u = 15.0;     // longitudinal speed [m/s] (dynamic_reconfigure, topic)
  double delta = 0.0;  // steering [rad] (dynamic_reconfigure, topic)
  double dt = 0.001;   // step [s]
  int publish_every = 1;
  double real_time_factor = 0.0;
  bool lockstep = false;
  double lockstep_timeout = 1.0;     // wall [s]
  double command_timeout = 0.5;      // sim [s] without a fresh yaw moment -> M_z = 0
  double yaw_moment_limit = 1e5;     // |M_z| applied [N m]
  double duration = 0.0;             // [s], 0 = forever
  bool start_at_equilibrium = true;  // initial (v, r) = the desired equilibrium for (delta, u)
  double initial_v = 0.0, initial_r = 0.0;  // otherwise [m/s], [rad/s]
  double perturb_time = -1.0;               // impact-like perturbation at this time [s] (< 0: none)
  double perturb_dv = 0.0, perturb_dr = 0.0;  // added to (v, r) then
  bool start_paused = false;

  // Private keys of the plant node (vehicle keys are read by VscParams): tyre_model ("pac2002"
  // or "linear"), u, delta, dt, publish_every, real_time_factor, lockstep, lockstep_timeout,
  // command_timeout, yaw_moment_limit, duration, start_at_equilibrium, initial/v, initial/r,
  // perturb/time, perturb/dv, perturb/dr, start_paused. Throws ParamError naming the key.
  static PlantSettings fromParams(const sim_core::ParamMap& map);
};

class VscPlant {
 public:
  VscPlant(const VscParams& p, TyreKind kind);

  void reset(const Eigen::Vector2d& x, double t);
  // One RK4 step of dt with steering delta, speed u and yaw moment Mz held.
  void step(double dt, double delta, double u, double Mz);

  const Eigen::Vector2d& x() const { return x_; }  // [v, r]
  double t() const { return t_; }
  double X() const { return X_; }
  double Y() const { return Y_; }
  double psi() const { return psi_; }
  double lateralAcceleration(double delta, double u, double Mz) const;
  const BicycleModel& model() const { return model_; }
  void setState(const Eigen::Vector2d& x) { x_ = x; }

 private:
  BicycleModel model_;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  double t_ = 0.0, X_ = 0.0, Y_ = 0.0, psi_ = 0.0;
};

// The desired state for (delta, u): the principal equilibrium of the model (bicycle_model.h).
// Throws std::runtime_error when there is none.
Equilibrium desiredEquilibrium(const BicycleModel& model, double delta, double u);

}  // namespace vsc_delay
