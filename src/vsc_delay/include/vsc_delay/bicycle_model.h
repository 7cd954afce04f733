// Bicycle model of paper 003, eqs. (1)-(2), with the yaw moment M_z of the stability controller
// (eq. 36) and linear (eq. 8) or PAC2002 (eq. 3) axle forces with the loads of eq. (4).
// State x = [v, r]: lateral speed of the CG [m/s], yaw rate [rad/s]; constant steering delta
// [rad] and longitudinal speed u > 0 [m/s].
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "vsc_delay/tyre.h"
#include "vsc_delay/vsc_params.h"

namespace vsc_delay {

struct AxleForces {
  double alpha_f = 0.0, alpha_r = 0.0;  // slip angles, paper axes [rad]
  double F_f = 0.0, F_r = 0.0;          // lateral axle forces [N]
};

class BicycleModel {
 public:
  BicycleModel(const VscParams& p, TyreKind kind);

  const VscParams& params() const { return p_; }
  TyreKind kind() const { return kind_; }

  double frontForce(double alpha) const;                     // [N]
  double rearForce(double alpha) const;                      // [N]
  double frontSlope(double alpha) const;                     // [N/rad]
  double rearSlope(double alpha) const;                      // [N/rad]
  double frontStiffness() const { return frontSlope(0.0); }  // C_f or |K_y| [N/rad]
  double rearStiffness() const { return rearSlope(0.0); }
  double frontPeak() const;  // largest |F_f| [N]
  double rearPeak() const;

  AxleForces forces(double v, double r, double delta, double u) const;
  // [v', r'] of eq. (36) with yaw moment Mz [N m].
  Eigen::Vector2d rhs(const Eigen::Vector2d& x, double delta, double u, double Mz = 0.0) const;
  // Jacobian d rhs / d x at Mz = const (eq. 35), analytic.
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& x, double delta, double u) const;
  // Lateral acceleration a_y = v' + u r [m/s^2].
  double lateralAcceleration(const Eigen::Vector2d& x, double delta, double u, double Mz) const;

 private:
  VscParams p_;
  TyreKind kind_;
  LinearTyre lin_f_, lin_r_;
  Pac2002Tyre pac_f_, pac_r_;
};

// Type of a planar equilibrium from its 2x2 Jacobian (the words of doc/interfaces.md).
std::string classifyEquilibrium(const Eigen::Matrix2d& J);

struct Equilibrium {
  double v = 0.0, r = 0.0;                      // [m/s], [rad/s]
  double beta = 0.0;                            // atan(v/u) [rad]
  Eigen::Matrix2d J = Eigen::Matrix2d::Zero();  // Jacobian (of the closed loop if gains given)
  double b0 = 0.0, c0 = 0.0;                    // trace, determinant of J
  std::string type;
  double alpha_f = 0.0, alpha_r = 0.0;
};

// Finds all equilibria of the closed loop
//   rhs(x) + [0, k_v (v - v0) - k_r (r - r0)] = 0     (k = K / I_z, eq. 19; no delay effect)
// for fixed (delta, u) on a grid of the slip angles (alpha_f, alpha_r) in (-pi/2, pi/2)^2 (a
// bijection with (v, r)), with Newton refinement. The grid of the first equation is built once;
// find() is cheap and may be called for many gains (Fig. 11).
class EquilibriumFinder {
 public:
  EquilibriumFinder(const BicycleModel& model, double delta, double u, int grid = 300);
  // Uncontrolled (k_v = k_r = 0) or closed loop around (v0, r0). Sorted by r, then v.
  std::vector<Equilibrium> find(double kv = 0.0, double kr = 0.0, double v0 = 0.0,
                                double r0 = 0.0) const;

 private:
  const BicycleModel& model_;
  double delta_, u_;
  int n_;
  std::vector<double> v_, r_, F_, G_;  // per grid node
  std::vector<int> cells_;             // cells where F changes sign
};

// The equilibrium used as the desired state (v0, r0): the one whose tyres are least saturated
// (smallest max(|alpha_f|, |alpha_r|)), i.e. the branch that continues the linear-range solution.
// Throws std::runtime_error when there is none.
Equilibrium principalEquilibrium(const std::vector<Equilibrium>& eqs);

}  // namespace vsc_delay
