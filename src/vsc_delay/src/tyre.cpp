#include "vsc_delay/tyre.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vsc_delay {

using sim_core::checkedParam;
using sim_core::ParamMap;
using sim_core::Range;

Pac2002Coefficients Pac2002Coefficients::fromParams(const ParamMap& map,
                                                    const std::string& prefix) {
  const auto any = Range::any();
  const auto pos = Range::positive();
  Pac2002Coefficients c;
  // C_y = p_Cy1 in (0, 2): above 2 the force would change sign before the slip saturates.
  c.p_Cy1 = checkedParam(map, prefix + "p_Cy1", Range::open(0.0, 2.0));
  c.p_Dy1 = checkedParam(map, prefix + "p_Dy1", pos);
  c.p_Dy2 = checkedParam(map, prefix + "p_Dy2", any);
  c.p_Dy3 = checkedParam(map, prefix + "p_Dy3", any);
  c.p_Ey1 = checkedParam(map, prefix + "p_Ey1", any);
  c.p_Ey2 = checkedParam(map, prefix + "p_Ey2", any);
  c.p_Ey3 = checkedParam(map, prefix + "p_Ey3", any);
  c.p_Ey4 = checkedParam(map, prefix + "p_Ey4", any);
  // ISO axes: the cornering stiffness is negative (see tyre.h).
  c.p_Ky1 = checkedParam(map, prefix + "p_Ky1",
                         {-std::numeric_limits<double>::infinity(), 0.0, true, true});
  c.p_Ky2 = checkedParam(map, prefix + "p_Ky2", pos);
  c.p_Ky3 = checkedParam(map, prefix + "p_Ky3", any);
  c.F_z0 = checkedParam(map, prefix + "F_z0", pos);
  c.gamma = checkedParam(map, prefix + "gamma", Range::closed(-0.5, 0.5));
  c.lambda_Cy = checkedParam(map, prefix + "lambda_Cy", pos, 1.0);
  c.lambda_Ey = checkedParam(map, prefix + "lambda_Ey", Range::nonNegative(), 1.0);
  c.lambda_Ky = checkedParam(map, prefix + "lambda_Ky", pos, 1.0);
  c.lambda_Fz0 = checkedParam(map, prefix + "lambda_Fz0", pos, 1.0);
  c.lambda_gamma_y = checkedParam(map, prefix + "lambda_gamma_y", Range::nonNegative(), 1.0);
  c.xi_2 = checkedParam(map, prefix + "xi_2", pos, 1.0);
  c.xi_3 = checkedParam(map, prefix + "xi_3", pos, 1.0);
  return c;
}

Pac2002Tyre::Pac2002Tyre(const Pac2002Coefficients& c, double Fz, double lambda_muy) : Fz_(Fz) {
  if (!(Fz > 0.0) || !std::isfinite(Fz)) throw std::invalid_argument("Pac2002Tyre: F_z <= 0");
  if (!(lambda_muy > 0.0)) throw std::invalid_argument("Pac2002Tyre: lambda_muy <= 0");
  const double gamma_y = c.gamma * c.lambda_gamma_y;  // (A.1)
  const double dfz = (Fz - c.F_z0) / c.F_z0;          // (A.1)
  Cy_ = c.p_Cy1 * c.lambda_Cy;                        // (A.1)
  const double mu =
      (c.p_Dy1 + c.p_Dy2 * dfz) * (1.0 - c.p_Dy3 * gamma_y * gamma_y) * lambda_muy;  // (A.2)
  Dy_ = mu * Fz * c.xi_2;                                                            // (A.2)
  E0_ = (c.p_Ey1 + c.p_Ey2 * dfz) * c.lambda_Ey;                                     // (A.3)
  Easym_ = c.p_Ey3 + c.p_Ey4 * gamma_y;                                              // (A.3)
  const double Ky0 = c.p_Ky1 * c.F_z0 *
                     std::sin(2.0 * std::atan(Fz / (c.p_Ky2 * c.F_z0 * c.lambda_Fz0))) *
                     c.lambda_Ky;                            // (A.4)
  Ky_ = Ky0 * (1.0 - c.p_Ky3 * std::abs(gamma_y)) * c.xi_3;  // (A.5)
  if (!(Dy_ > 0.0)) throw std::invalid_argument("Pac2002Tyre: peak factor D_y <= 0");
}

double Pac2002Tyre::Ey(double alpha_iso) const {
  const double s = alpha_iso > 0.0 ? 1.0 : (alpha_iso < 0.0 ? -1.0 : 0.0);
  const double E = E0_ * (1.0 - Easym_ * s);  // (A.3)
  return E < 1.0 ? E : 1.0;                   // PAC2002 limits E_y <= 1
}

double Pac2002Tyre::forceIso(double alpha_iso) const {
  const double B = Ky_ / (Cy_ * Dy_);  // (A.5)
  const double E = Ey(alpha_iso);
  const double x = B * alpha_iso;
  return Dy_ * std::sin(Cy_ * std::atan(x - E * (x - std::atan(x))));  // (3)
}

double Pac2002Tyre::forceIsoSlope(double alpha_iso) const {
  const double B = Ky_ / (Cy_ * Dy_);
  const double E = Ey(alpha_iso);
  const double x = B * alpha_iso;
  const double psi = x - E * (x - std::atan(x));
  const double dpsi = B * (1.0 - E * x * x / (1.0 + x * x));
  return Dy_ * std::cos(Cy_ * std::atan(psi)) * Cy_ / (1.0 + psi * psi) * dpsi;
}

}  // namespace vsc_delay
