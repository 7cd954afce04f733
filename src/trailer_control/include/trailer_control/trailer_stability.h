// Linear stability of the controlled straight reversing of the car-trailer (paper 000, eqs.
// 15-19), extended by the feedback delay tau, a first-order measurement filter T_f and a
// sample-and-hold controller of period T_s. No ROS: Eigen, std and trailer_dynamics' core.
//
// Closed loop: x' = A x + b delta(t), A = M^-1 D, b = M^-1 B (trailer_dynamics::linearise), and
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

#include "trailer_control/dde_roots.h"
#include "trailer_dynamics/car_trailer_model.h"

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

// Throws trailer_dynamics::ParamError naming "delay", "filter", "sample" or "lag" when a value is
// not finite or negative (or absurdly large: > 100 s).
void validate(const LoopOptions& o);
void validate(const TrailerGains& g);  // finite; ParamError "P_Y", "P_psi1", "P_psi2"

struct Spectrum {
  std::vector<std::complex<double>> roots;  // rightmost first
  double max_re = 0.0;                      // [1/s]
  int unstable = 0;                         // roots (multipliers) with Re > 1e-9 (|mu| > 1)
  bool converged = true;                    // root engine self-check
  int nodes_used = 0;                       // Chebyshev nodes (0: no delay or sampled)
};

// The loop with a first-order lag T > 0 [s] between the delayed scalar and the input b (one more
// state, last): T d' = u(t - tau) - d, x' = A x + b d.
RankOneDde withInputLag(const RankOneDde& sys, double T);

// Spectrum of the exact sample-and-hold map of a continuous rank-one loop (delay sys.tau).
Spectrum sampledSpectrum(const RankOneDde& sys, double T_s, int count = 6);

// The discrete-time map itself (state [z; held samples]) for tests.
Eigen::MatrixXd sampledMap(const RankOneDde& sys, double T_s);

class TrailerStability {
 public:
  // Linearises once at speed V [m/s] (V < 0 reversing). Throws ParamError on bad p or V.
  TrailerStability(const trailer_dynamics::CarTrailerParams& p, double V);

  double speed() const { return V_; }
  const trailer_dynamics::Linearisation& linearisation() const { return lin_; }

  // The continuous rank-one loop (with the filter state when T_f > 0, the actuator state when
  // T_a > 0; the delay o.tau).
  RankOneDde closedLoop(const TrailerGains& g, const LoopOptions& o) const;

  // Rightmost `count` roots, max_re and the unstable count (continuous or sampled).
  Spectrum spectrum(const TrailerGains& g, const LoopOptions& o, int count = 6) const;

  // Real part of the rightmost root only (the chart and optimiser cost function).
  double maxRe(const TrailerGains& g, const LoopOptions& o) const;

 private:
  double V_;
  trailer_dynamics::Linearisation lin_;
};

// An axis "A:B:N": N >= 1 equally spaced values from A to B (N = 1 gives A).
struct GridAxis {
  double lo = 0.0, hi = 0.0;
  int n = 1;
  double at(int i) const { return n <= 1 ? lo : lo + (hi - lo) * i / (n - 1); }
};
// Parses "A:B:N"; throws ParamError(key) with the reason.
GridAxis parseAxis(const std::string& text, const std::string& key);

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
                                       const GridAxis& py, const GridAxis& ppsi1,
                                       const LoopOptions& o, const ChartOptions& co = {});

// ---- Optimisation of the rightmost real part (non-smooth min-max) ----

struct Box2 {
  double x_lo, x_hi, y_lo, y_hi;
};

struct OptimumResult {
  double x = 0.0, y = 0.0;  // minimiser
  double f = 0.0;           // minimum value (the triple root s when refinement found one)
  double f_engine = std::numeric_limits<double>::quiet_NaN();  // f(x, y) as computed
  int evaluations = 0;
  std::string refinement;  // what the final refinement did ("nelder-mead", "tie-2", ...)
  std::vector<std::complex<double>> active;  // roots within 1e-6 of max_re at the optimum
  double triple_root = std::numeric_limits<double>::quiet_NaN();  // s of D = D' = D'' = 0
};

struct OptimiseOptions {
  int grid = 17;         // coarse multi-start grid per axis
  int starts = 5;        // best grid points started from
  double tol = 1e-10;    // Nelder-Mead size tolerance relative to the box
  int max_evals = 6000;  // per start
};

// The cost and, optionally, what the refinement uses.
struct MaxReProblem {
  std::function<double(double, double)> f;  // rightmost real part at (x, y); +inf if undefined
  // Rightmost roots at (x, y) (for the tie-following refinement).
  std::function<std::vector<std::complex<double>>(double, double)> roots;
  // D(lambda; x, y), which must be affine in (x, y) (true for the gains of a rank-one loop:
  // D = det(lambda I - A) - e^{-lambda tau} k^T adj(lambda I - A) b is linear in k). Used to
  // solve for a triple real root (multiplicity-induced dominancy) exactly.
  std::function<std::complex<double>(double, double, std::complex<double>)> characteristic;
};

// Minimises f over the box: coarse grid, Nelder-Mead with restarts from the best grid minima,
// then a refinement by the structure of the active roots at the Nelder-Mead point (a triple
// real root, or a tie of two or three root groups); a refined point is kept only if f is
// lower there. The result may leave the box slightly when the optimum lies outside.
OptimumResult minimiseMaxRe(const MaxReProblem& problem, const Box2& box,
                            const OptimiseOptions& opt = {});

// Triple real root of an affine D(lambda; x, y) near s0: solves D = D' = D'' = 0 for (s, x, y)
// (derivatives by Cauchy integrals). Returns false if it does not converge.
bool tripleRealRoot(
    const std::function<std::complex<double>(double, double, std::complex<double>)>& D, double s0,
    double& s, double& x, double& y);

// The most stable (P_Y, P_psi1) for fixed P_psi2: x = P_Y, y = P_psi1.
OptimumResult optimiseGains(const TrailerStability& model, double P_psi2, const LoopOptions& o,
                            const Box2& box, const OptimiseOptions& opt = {});

// Default search box for optimiseGains/charts: P_Y in [-3, 0) rad/m, P_psi1 in [-5, 30] scaled
// with the vehicle (works for the paper's two vehicles).
Box2 defaultGainBox();

}  // namespace trailer_control
