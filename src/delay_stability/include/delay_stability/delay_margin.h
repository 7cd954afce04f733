// Delay margin of a rank-one loop x' = A x + b u(t - tau), u = k^T x:
//
//   D(lambda) = p(lambda) - e^{-lambda tau} q(lambda),  p = det(lambda I - A),
//   q = k^T adj(lambda I - A) b,  loop gain G = q / p.
//
// A root reaches the imaginary axis at lambda = i omega only where |G(i omega)| = 1, i.e. at the
// positive real roots w = omega^2 of the polynomial |p(i omega)|^2 - |q(i omega)|^2 (degree n in
// w), and then at tau = (arg G(i omega) + 2 k pi) / omega. The margin is the smallest such tau
// when the loop is stable at tau = 0 (0 when it is not, +inf when no frequency has |G| = 1).
// The single-point version polishes each crossing frequency on G itself and verifies the
// result with the root engine; where that check fails it falls back to bisection on the
// spectral abscissa. The map version works on the polynomials only (affine in two gains).
//
// Generic: no vehicle knowledge (moves to delay_stability with the root engine).
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "delay_stability/d_boundary.h"
#include "delay_stability/dde_roots.h"

namespace delay_stability {

// Real polynomials, ascending coefficients (c[0] + c[1] s + ...).
using Poly = std::vector<double>;
std::complex<double> polyEval(const Poly& c, std::complex<double> s);
// Coefficients of det(s I - M) (monic, degree n) from the eigenvalues of M.
Poly charPoly(const Eigen::MatrixXd& M);
// Strict Hurwitz test (all roots in Re < 0) by the Routh array; false on a zero pivot.
bool hurwitzStable(const Poly& c);

struct DelayMarginResult {
  // Smallest tau >= 0 at which the loop is not stable: 0 when unstable without delay, +inf when
  // stable for every tau [s].
  double tau_margin = 0.0;
  double omega = std::numeric_limits<double>::quiet_NaN();  // crossing frequency [rad/s]
  std::string method = "crossing";                          // "crossing" or "bisection" (fallback)
  std::vector<double> crossing_omegas;                      // every omega > 0 with |G(i omega)| = 1
  double max_re_0 = 0.0;  // rightmost real part without delay [1/s]
};

struct DelayMarginOptions {
  bool verify = true;      // check the crossing result with the root engine
  double tau_max = 100.0;  // bisection fallback: search limit [s]
};

// The loop's tau is ignored. Throws std::invalid_argument on a bad system.
DelayMarginResult delayMargin(const RankOneDde& sys, const DelayMarginOptions& opt = {});

// The text answer of the tools' delay-margin commands (without --json), one line in the stream's
// precision: "unstable without delay (max_re M)" (tau_margin 0), "stable for every delay"
// (+inf), else "tau_margin T s at omega W rad/s (METHOD)".
void writeMarginLine(std::ostream& out, double tau_margin, double omega, const std::string& method,
                     double max_re_0);

// Second method: the smallest tau in [0, tau_max] with max_re(tau) >= 0, by scanning with steps
// `step` and bisection to `tol` (+inf if none). Used as the fallback and by the tests.
double spectralAbscissaMargin(const RankOneDde& sys, double tau_max, double step,
                              double tol = 1e-10);

// Margins over a gain grid of an affine rank-one loop (continuous, L.tau ignored).
struct MarginPoint {
  double x = 0.0, y = 0.0;
  double tau_margin = 0.0;  // as above
  double omega = std::numeric_limits<double>::quiet_NaN();
  double max_re_0 = 0.0;  // rightmost real part at tau = 0
  // Some small delay makes the decay faster: at tau = 0 the loop is stable and every rightmost
  // root moves left with the delay (Re d lambda / d tau < 0 at tau = 0+, simple roots).
  bool delay_helps = false;
};

class MarginMap {
 public:
  explicit MarginMap(const AffineLoop& L);  // throws std::invalid_argument
  MarginPoint at(double x, double y) const;
  // Row-major, x outer. Progress callback from the workers (serialised).
  std::vector<MarginPoint> grid(const std::vector<double>& xs, const std::vector<double>& ys,
                                int threads = 2,
                                const std::function<void(long, long)>& progress = nullptr) const;

 private:
  Poly p_, q0_, q1_, q2_;
};

// Crossing frequencies and the margin from the polynomials (exposed for tests).
DelayMarginResult polyDelayMargin(const Poly& p, const Poly& q);

}  // namespace delay_stability
