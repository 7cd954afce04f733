// D-subdivision of the gain plane (k_v, k_r) for the 2-state delayed model, eqs. (22)-(27) and
// their shifted versions for a decay rate zeta, eq. (39): on a boundary a root sits at
// lambda = -zeta + i omega.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "vsc_delay/linear_analysis.h"

namespace vsc_delay {

// Static boundary (24) shifted by zeta: n_v k_v + n_r k_r = rhs (a root at lambda = -zeta).
struct StaticLine {
  double n_v = 0.0, n_r = 0.0, rhs = 0.0;
  // Points of the line for k_v in [kv_lo, kv_hi] (or k_r when the line is vertical).
  std::vector<Eigen::Vector2d> sample(double kv_lo, double kv_hi, double kr_lo, double kr_hi,
                                      int n) const;
};
StaticLine staticLine(const PlantMatrix& A, double tau, double zeta = 0.0);

// Point of the (shifted) dynamic D-curve (25)-(26) at frequency omega > 0: the gains for which
// lambda = -zeta + i omega is a root. Closed form (D is linear in the gains for fixed lambda).
Eigen::Vector2d dCurvePoint(const PlantMatrix& A, double tau, double omega, double zeta = 0.0);

struct DCurve {
  std::vector<double> omega;
  std::vector<Eigen::Vector2d> k;  // (k_v, k_r)
};
DCurve dCurve(const PlantMatrix& A, double tau, double zeta, double omega_max, int n);

// R(omega), S(omega): real and imaginary parts of D(-zeta + i omega) e^{-zeta tau}... written
// as in (22)-(23) for zeta = 0 and for the shifted characteristic function (39) otherwise.
double funcR(const PlantMatrix& A, double kv, double kr, double tau, double omega,
             double zeta = 0.0);
double funcS(const PlantMatrix& A, double kv, double kr, double tau, double omega,
             double zeta = 0.0);

// Number of characteristic roots with Re lambda > -zeta by Stepan's formula (27):
// N = 1 + sum_k (-1)^k sgn S(rho_k) over the positive zeros rho_1 >= rho_2 >= ... of R.
// The zeros are bracketed on a grid fine enough for the bound |omega| <= omega_bound of all zeros
// and refined by bisection. Returns -1 when a zero of R is also (numerically) a zero of S, i.e.
// on a D-curve, where the count is not defined.
int stepanCount(const PlantMatrix& A, double kv, double kr, double tau, double zeta = 0.0);

}  // namespace vsc_delay
