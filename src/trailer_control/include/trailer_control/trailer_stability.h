// Linear stability of the controlled straight reversing of the car-trailer (paper 000, eqs.
// 15-19), extended by the feedback delay tau, a first-order measurement filter T_f and a
// sample-and-hold controller of period T_s. No ROS: Eigen, std and trailer_model.
//
// Closed loop: x' = A x + b delta(t), A = M^-1 D, b = M^-1 B (trailer_model::linearise), and
//   continuous:   delta(t) = u(t - tau), u = k^T x, k = -[0, 0, 0, P_Y, P_psi1, P_psi2]
//   with filter:  T_f u_f' = k^T x - u_f,  delta(t) = u_f(t - tau)
//                 (one filter state is exact: a common first-order filter on Y, psi1, psi2
//                 commutes with the linear combination k^T x)
//   sampled:      m_j = (k^T x or u_f)(j T_s), delta(t) = m_j on [j T_s + tau, (j+1) T_s + tau);
//                 exact discrete-time map of the state and the held samples; a multiplier mu of
//                 the map is reported as the exponent lambda = ln(mu) / T_s (principal branch).
//   actuator lag: T_a delta' = cmd(t) - delta, cmd the delayed (held) command: one more state
//                 between the delayed scalar and the plant.
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "delay_stability/dde_roots.h"
#include "delay_stability/grid_axis.h"
#include "delay_stability/max_re_minimiser.h"
#include "delay_stability/sampled_spectrum.h"
#include "trailer_model/car_trailer_model.h"

namespace trailer_control {

struct TrailerGains {
  double P_Y = 0.0;     // lateral position gain [rad/m]
  double P_psi1 = 0.0;  // car yaw angle gain [-]
  double P_psi2 = 0.0;  // hitch angle gain [-]
};

struct LoopOptions {
  double tau = 0.0;  // feedback delay [s], >= 0
  double T_f = 0.0;  // measurement filter time constant [s], 0 = no filter
  double T_s = 0.0;  // sample-and-hold period [s], 0 = continuous controller
  double T_a = 0.0;  // first-order steering-actuator lag [s], 0 = none: T_a delta' = cmd - delta
};

// Throws sim_core::ParamError naming "delay", "filter", "sample" or "lag" when a value is
// not finite or negative (or absurdly large: > 100 s).
void validate(const LoopOptions& o);
void validate(const TrailerGains& g);  // finite; ParamError "P_Y", "P_psi1", "P_psi2"

// ---- The car-trailer loop ----

class TrailerStability {
 public:
  // Linearises once at speed V [m/s] (V < 0 reversing). Throws ParamError on bad p or V.
  TrailerStability(const trailer_model::CarTrailerParams& p, double V);

  double speed() const { return V_; }
  const trailer_model::Linearisation& linearisation() const { return lin_; }

  // The continuous rank-one loop (with the filter state when T_f > 0, the actuator state when
  // T_a > 0; the delay o.tau).
  delay_stability::RankOneDde closedLoop(const TrailerGains& g, const LoopOptions& o) const;

  // Rightmost `count` roots, max_re and the unstable count (continuous or sampled).
  delay_stability::Spectrum spectrum(const TrailerGains& g, const LoopOptions& o,
                                     int count = 6) const;

  // Real part of the rightmost root only (the chart and optimiser cost function).
  double maxRe(const TrailerGains& g, const LoopOptions& o) const;

 private:
  double V_;
  trailer_model::Linearisation lin_;
};

struct ChartPoint {
  double P_Y = 0.0, P_psi1 = 0.0;
  double max_re = 0.0;
  int unstable = 0;
  bool converged = true;
};

struct ChartOptions {
  int threads = 2;  // worker threads (>= 1)
  // Called from the worker threads (serialised by the chart) with points done and total.
  std::function<void(long done, long total)> progress;
};

// Chart over P_Y (py axis) x P_psi1 (ppsi1 axis) at fixed P_psi2; row-major: P_Y outer.
std::vector<ChartPoint> stabilityChart(const TrailerStability& model, double P_psi2,
                                       const delay_stability::GridAxis& py,
                                       const delay_stability::GridAxis& ppsi1, const LoopOptions& o,
                                       const ChartOptions& co = {});

// ---- Optimal gains (delay_stability's max-Re minimiser) ----

// The most stable (P_Y, P_psi1) for fixed P_psi2: x = P_Y, y = P_psi1.
delay_stability::OptimumResult optimiseGains(const TrailerStability& model, double P_psi2,
                                             const LoopOptions& o, const delay_stability::Box2& box,
                                             const delay_stability::OptimiseOptions& opt = {});

// Default search box for optimiseGains/charts: P_Y in [-3, 0) rad/m, P_psi1 in [-5, 30] scaled
// with the vehicle (works for the paper's two vehicles).
delay_stability::Box2 defaultGainBox();

}  // namespace trailer_control
