#include "vsc_delay/linear_analysis.h"

#include <cmath>

namespace vsc_delay {

using cd = std::complex<double>;

PlantMatrix linearMatrix(const VscParams& p, double u) {
  const double m = p.m, Iz = p.I_z, a = p.a, b = p.b, Cf = p.C_f, Cr = p.C_r;
  const double s = Cf * a - Cr * b;
  PlantMatrix M;
  M.A << -(Cf + Cr) / (m * u), -(u + s / (m * u)),  // (13)
      -s / (Iz * u), -(Cf * a * a + Cr * b * b) / (Iz * u);
  return M;
}

Eigen::Vector2d linearEquilibrium(const VscParams& p, double u, double delta) {
  const double l = p.l(), Cf = p.C_f, Cr = p.C_r, m = p.m;
  const double den = Cf * Cr * l * l - (Cf * p.a - Cr * p.b) * m * u * u;  // (11)
  const double r0 = Cf * Cr * l * u / den * delta;
  const double v0 = (Cf * Cr * l * p.b - m * u * u * Cf * p.a) * u / den * delta;
  return {v0, r0};
}

std::optional<double> criticalSpeed(const VscParams& p) {
  const double s = p.understeerMoment();
  if (!(s > 0.0)) return std::nullopt;
  return std::sqrt(p.C_f * p.C_r * p.l() * p.l() / (p.m * s));  // (16)
}

std::optional<double> criticalDelay(double b0, double c0) {
  if (!(c0 < 0.0)) return std::nullopt;
  return (b0 - std::sqrt(b0 * b0 - 2.0 * c0)) / c0;  // (33)
}

std::optional<double> tauStar(double b0, double c0) {
  const double d = 8.0 * c0 - 2.0 * b0 * b0;
  if (!(d > 0.0)) return std::nullopt;
  return 4.0 / std::sqrt(d);  // (42)
}

std::optional<double> zetaMaxTripleRoot(double b0, double c0, double tau) {
  if (!(tau > 0.0)) return std::nullopt;
  const double disc = tau * tau * (b0 * b0 - 4.0 * c0) + 8.0;
  const auto ts = tauStar(b0, c0);
  if (disc < 0.0 || (ts && tau >= *ts)) return std::nullopt;
  return (-tau * b0 + 4.0 - std::sqrt(disc)) / (2.0 * tau);  // (41)
}

Eigen::Vector2d tripleRootGains(const PlantMatrix& M, double tau, double zeta) {
  const double lam = -zeta, b0 = M.b0(), c0 = M.c0();
  const double P = lam * lam - b0 * lam + c0, dP = 2.0 * lam - b0;
  const double e = std::exp(lam * tau);
  // D(lambda) e^{lambda tau} = P e^{lambda tau} - q0 + lambda k_r has a triple root at lam:
  const double kr = -e * (dP + tau * P);
  const double q0 = P * e + lam * kr;
  const double kv = (q0 - M.a11() * kr) / M.a12();
  return {kv, kr};
}

delay_stability::RankOneDde rankOne(const PlantMatrix& M, double kv, double kr, double tau) {
  delay_stability::RankOneDde s;
  s.A = M.A;
  s.b = Eigen::Vector2d(0.0, 1.0);
  s.k = Eigen::Vector2d(kv, -kr);
  s.tau = tau;
  return s;
}

cd characteristic21(const PlantMatrix& M, double kv, double kr, double tau, cd lam, cd* d1,
                    cd* d2) {
  const double b0 = M.b0(), c0 = M.c0();
  const double q0 = M.a11() * kr + M.a12() * kv;
  const cd E = std::exp(-lam * tau);
  const cd Q = q0 - lam * kr;
  if (d1) *d1 = 2.0 * lam - b0 + kr * E + tau * Q * E;
  if (d2) *d2 = 2.0 - 2.0 * tau * kr * E - tau * tau * Q * E;
  return lam * lam - b0 * lam + c0 - Q * E;  // (21)
}

}  // namespace vsc_delay
