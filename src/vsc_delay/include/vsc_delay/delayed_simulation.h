// Simulation of the delayed closed loop (36) with controller (7):
//   x'(t) = f(x(t)) + [0, k_v (v(t - tau) - v0) - k_r (r(t - tau) - r0)]      (k = K / I_z)
// fixed-step RK4 on a grid with tau an integer number of steps; delayed values at the half steps
// by cubic Hermite interpolation of the computed solution (keeps fourth order). The history is
// constant on [-tau, 0) and x(0) may differ from it (the impact-like perturbations of section 5.3).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "vsc_delay/bicycle_model.h"

namespace vsc_delay {

struct LoopSetup {
  double delta = 0.0;         // steering [rad]
  double u = 15.0;            // speed [m/s]
  double kv = 0.0, kr = 0.0;  // scaled gains k_v [1/(m s)] ... (eq. 19) [rad/(m s)], [1/s]
  double tau = 0.0;           // feedback delay [s]
  double v0 = 0.0, r0 = 0.0;  // desired equilibrium [m/s], [rad/s]
};

struct SimOptions {
  double duration = 10.0;    // [s]
  double dt_max = 0.005;     // largest step [s]; the step is tau / ceil(tau / dt_max)
  int sample_every = 1;      // keep every n-th step in the output
  double beta_limit = 1.45;  // stop when |atan(v/u)| exceeds it [rad]
  double r_limit = 10.0;     // stop when |r| exceeds it [rad/s]
};

struct Trajectory {
  std::vector<double> t;           // [s]
  std::vector<Eigen::Vector2d> x;  // [v, r]
  bool diverged = false;           // left the (beta, r) window
};

// history: constant state on [-tau, 0); x0: state at t = 0.
Trajectory simulateDelayedLoop(const BicycleModel& model, const LoopSetup& s,
                               const Eigen::Vector2d& history, const Eigen::Vector2d& x0,
                               const SimOptions& opt = SimOptions());

// Decay rate of |x(t) - x_eq| by a least-squares fit of log of its running envelope over
// [t0, t1] (the local maxima of the distance); returns the slope (negative when decaying).
double fittedExponent(const Trajectory& tr, const Eigen::Vector2d& x_eq, double t0, double t1);

}  // namespace vsc_delay

namespace vsc_delay {

// Phase plane of the delayed loop (Figs. 9-10): one trajectory per constant initial history
// (beta_i, r_j) (with x(0) equal to it), on `threads` threads.
std::vector<Trajectory> phasePlane(const BicycleModel& model, const LoopSetup& s,
                                   const std::vector<Eigen::Vector2d>& beta_r_starts,
                                   const SimOptions& opt, int threads = 2);

}  // namespace vsc_delay
