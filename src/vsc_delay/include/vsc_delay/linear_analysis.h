// Closed forms of paper 003 for the 2-state delayed model
//   x' = A x(t) + B x(t - tau),  B = [0 0; k_v -k_r]          (eqs. 18-19)
// with A = [a11 a12; a21 a22] either the completely linearised matrix (13) or the Jacobian (35)
// of the non-linear model at an equilibrium. b0 = tr A, c0 = det A.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <optional>

#include "delay_stability/dde_roots.h"
#include "vsc_delay/vsc_params.h"

namespace vsc_delay {

struct PlantMatrix {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  double a11() const { return A(0, 0); }
  double a12() const { return A(0, 1); }
  double b0() const { return A.trace(); }
  double c0() const { return A.determinant(); }
};

// Eq. (13) (as restored in paper-notes.md) for speed u > 0, cornering stiffnesses C_f, C_r.
PlantMatrix linearMatrix(const VscParams& p, double u);
// Eq. (11): the steady state of the completely linearised model [v0, r0].
Eigen::Vector2d linearEquilibrium(const VscParams& p, double u, double delta);
// Eq. (16): critical speed of an oversteer vehicle [m/s]; empty when C_f a - C_r b <= 0.
std::optional<double> criticalSpeed(const VscParams& p);

// Eq. (33): critical delay when c0 < 0 (unstable uncontrolled); empty otherwise [s].
std::optional<double> criticalDelay(double b0, double c0);
// Eq. (42): tau_star; empty unless b0^2 < 4 c0 [s].
std::optional<double> tauStar(double b0, double c0);
// Eq. (41): zeta_max [1/s] where the rightmost root is a triple real root; empty when
// tau >= tau_star or tau <= 0.
std::optional<double> zetaMaxTripleRoot(double b0, double c0, double tau);
// The gains (k_v, k_r) at which lambda = -zeta (of eq. 41) is a triple root of D.
Eigen::Vector2d tripleRootGains(const PlantMatrix& A, double tau, double zeta);

// The rank-one form used by delay_stability::rightmostRoots: b = [0, 1], k = [k_v, -k_r].
delay_stability::RankOneDde rankOne(const PlantMatrix& A, double kv, double kr, double tau);

// D(lambda) of eq. (21) (and dD/dlambda, d2D/dlambda2 when asked): the closed form, not the
// generic determinant.
std::complex<double> characteristic21(const PlantMatrix& A, double kv, double kr, double tau,
                                      std::complex<double> lambda,
                                      std::complex<double>* d1 = nullptr,
                                      std::complex<double>* d2 = nullptr);

}  // namespace vsc_delay
