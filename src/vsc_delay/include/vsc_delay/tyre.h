// Lateral tyre forces of paper 003: linear (eq. 8) and PAC2002 pure lateral slip (eq. 3 with
// Appendix A.1-A.5, shift factors zero).
//
// SIGN CONVENTION (the one place it is written down):
// - PAC2002 coefficients are given in ISO axes: p_Ky1 < 0, so the cornering stiffness
//   K_y < 0 and F_y ~ K_y alpha_iso. forceIso() evaluates A.1-A.5 literally in ISO axes,
//   including the sgn(alpha_iso) of the curvature factor E_y (A.3).
// - The paper's equations (1), (2), (8) use alpha = delta - atan((v + a r)/u) (front),
//   alpha = -atan((v - b r)/u) (rear) and F = C alpha with C > 0: a positive paper slip angle
//   pushes the axle to the left (+y). That slip angle is minus the ISO one, alpha_iso = -alpha,
//   while the force axis (+y to the left) is the same. Hence
//       force(alpha) = forceIso(-alpha),   dforce/dalpha(0) = |K_y| = -K_y > 0.
//   Everything outside this file uses the paper's alpha and force().
#pragma once

#include <string>

#include "sim_core/param_map.h"

namespace vsc_delay {

// PAC2002 coefficients of Table 2 plus the user scaling factors (default 1).
struct Pac2002Coefficients {
  double p_Cy1 = 0.0, p_Dy1 = 0.0, p_Dy2 = 0.0, p_Dy3 = 0.0;
  double p_Ey1 = 0.0, p_Ey2 = 0.0, p_Ey3 = 0.0, p_Ey4 = 0.0;
  double p_Ky1 = 0.0, p_Ky2 = 0.0, p_Ky3 = 0.0;
  double F_z0 = 0.0;   // nominal load [N]
  double gamma = 0.0;  // camber [rad]
  double lambda_Cy = 1.0, lambda_Ey = 1.0, lambda_Ky = 1.0, lambda_Fz0 = 1.0;
  double lambda_gamma_y = 1.0, xi_2 = 1.0, xi_3 = 1.0;

  // Reads the `tyre/...` keys (doc/interfaces.md) plus the optional `tyre/lambda_*`, `tyre/xi_*`.
  // Throws sim_core::ParamError naming the key.
  static Pac2002Coefficients fromParams(const sim_core::ParamMap& map,
                                        const std::string& prefix = "tyre/");
};

// One axle as one PAC2002 "tyre" carrying the axle load F_z (eq. 4 gives axle loads; this
// package uses the per-axle split: the Table 2 coefficients are applied to the axle load).
class Pac2002Tyre {
 public:
  // Fz: vertical load [N] > 0; lambda_muy: friction scaling of this axle (mu_f or mu_r).
  Pac2002Tyre(const Pac2002Coefficients& c, double Fz, double lambda_muy);

  double forceIso(double alpha_iso) const;                       // eq. (3) in ISO axes [N]
  double forceIsoSlope(double alpha_iso) const;                  // d forceIso / d alpha_iso [N/rad]
  double force(double alpha) const { return forceIso(-alpha); }  // paper axes [N]
  double slope(double alpha) const { return -forceIsoSlope(-alpha); }  // d force/d alpha [N/rad]

  double Ky() const { return Ky_; }  // ISO cornering stiffness (A.5), < 0 [N/rad]
  double Cy() const { return Cy_; }
  double Dy() const { return Dy_; }  // peak factor [N]
  double Ey(double alpha_iso) const;
  double Fz() const { return Fz_; }

 private:
  double Fz_, Cy_, Dy_, Ky_, E0_, Easym_;
};

// Linear tyre, eq. (8): F = C alpha (paper axes, C > 0).
struct LinearTyre {
  double C = 0.0;  // cornering stiffness [N/rad]
  double force(double alpha) const { return C * alpha; }
  double slope(double /*alpha*/) const { return C; }
};

}  // namespace vsc_delay
