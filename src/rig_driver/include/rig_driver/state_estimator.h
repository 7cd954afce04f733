// What the rig does not measure: the speeds sigma1, sigma2, sigma3 of eq. (12) from filtered
// derivatives of Y, psi1, psi2 (sampled at the controller's clock), and X by integrating the
// kinematics of eq. (1). Also the mapping of the controller's clock onto the ROS clock.
#pragma once

#include <cstdint>

namespace rig_driver {

class StateEstimator {
 public:
  // tau: time constant of the first-order filter on the finite differences [s] (0 = none).
  explicit StateEstimator(double tau = 0.02) : tau_(tau) {}

  struct Estimate {
    double X = 0.0;       // integrated along-road position of C1 [m]
    double sigma1 = 0.0;  // lateral speed of C1 in the car frame [m/s]
    double sigma2 = 0.0;  // yaw rate of the car [rad/s]
    double sigma3 = 0.0;  // yaw rate of the trailer [rad/s]
  };

  // Sample at controller time t [s]: Y [m], psi1, psi2 [rad], V [m/s]. Samples whose time does
  // not increase are ignored (the previous estimate is returned).
  const Estimate& update(double t, double Y, double psi1, double psi2, double V);
  void reset();
  void setTau(double tau) { tau_ = tau; }
  const Estimate& estimate() const { return e_; }

 private:
  double tau_;
  bool started_ = false;
  double t_ = 0, Y_ = 0, psi1_ = 0, psi2_ = 0;
  double dY_ = 0, dpsi1_ = 0, dpsi2_ = 0;  // filtered derivatives
  Estimate e_;
};

// Maps the controller's clock onto the local clock: offset = min over samples of
// (receive time - controller time), allowed to creep up by `creep` [s/s] so that clock drift
// and a one-off long delay do not stick. Stamp = controller time + offset.
class ClockMapper {
 public:
  explicit ClockMapper(double creep = 1e-4) : creep_(creep) {}
  // Returns the stamp [s] of a sample taken at controller time t_ctrl, received at t_recv.
  double update(double t_recv, double t_ctrl);
  void reset() { started_ = false; }
  double offset() const { return offset_; }

 private:
  double creep_;
  bool started_ = false;
  double offset_ = 0.0, last_recv_ = 0.0;
};

}  // namespace rig_driver
