#include "vsc_delay/d_subdivision.h"

#include <algorithm>
#include <cmath>

namespace vsc_delay {

using cd = std::complex<double>;

std::vector<Eigen::Vector2d> StaticLine::sample(double kv_lo, double kv_hi, double kr_lo,
                                                double kr_hi, int n) const {
  std::vector<Eigen::Vector2d> pts;
  n = std::max(n, 2);
  if (std::abs(n_r) >= 1e-12 * std::abs(n_v)) {
    for (int i = 0; i < n; ++i) {
      const double kv = kv_lo + (kv_hi - kv_lo) * i / (n - 1);
      pts.emplace_back(kv, (rhs - n_v * kv) / n_r);
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const double kr = kr_lo + (kr_hi - kr_lo) * i / (n - 1);
      pts.emplace_back(rhs / n_v, kr);
    }
  }
  return pts;
}

StaticLine staticLine(const PlantMatrix& M, double tau, double zeta) {
  const double lam = -zeta;
  StaticLine s;
  s.n_v = M.a12();
  s.n_r = M.a11() + zeta;  // (24) for zeta = 0
  s.rhs = (lam * lam - M.b0() * lam + M.c0()) * std::exp(lam * tau);
  return s;
}

Eigen::Vector2d dCurvePoint(const PlantMatrix& M, double tau, double omega, double zeta) {
  const cd lam(-zeta, omega);
  const cd H = (lam * lam - M.b0() * lam + M.c0()) * std::exp(lam * tau);
  // a12 k_v + (a11 - lambda) k_r = P(lambda) e^{lambda tau}: real and imaginary parts
  const double kr = -H.imag() / omega;                             // (26) for zeta = 0
  const double kv = (H.real() - (M.a11() + zeta) * kr) / M.a12();  // (25) for zeta = 0
  return {kv, kr};
}

DCurve dCurve(const PlantMatrix& M, double tau, double zeta, double omega_max, int n) {
  DCurve c;
  n = std::max(n, 2);
  for (int i = 1; i <= n; ++i) {
    const double w = omega_max * i / n;
    c.omega.push_back(w);
    c.k.push_back(dCurvePoint(M, tau, w, zeta));
  }
  return c;
}

double funcR(const PlantMatrix& M, double kv, double kr, double tau, double omega, double zeta) {
  return characteristic21(M, kv, kr, tau, cd(-zeta, omega)).real();
}

double funcS(const PlantMatrix& M, double kv, double kr, double tau, double omega, double zeta) {
  return characteristic21(M, kv, kr, tau, cd(-zeta, omega)).imag();
}

int stepanCount(const PlantMatrix& M, double kv, double kr, double tau, double zeta) {
  // Shifted quasi-polynomial D(lambda_hat - zeta) = lh^2 - B lh + C - (qh - lh krh) e^{-lh tau}
  const double C = M.c0() + M.b0() * zeta + zeta * zeta;
  const double ez = std::exp(zeta * tau);
  const double qh = (M.a11() * kr + M.a12() * kv + zeta * kr) * ez;
  const double krh = kr * ez;
  // every zero of R satisfies omega^2 <= |C| + |qh| + |krh| omega
  const double wb =
      0.5 * (std::abs(krh) + std::sqrt(krh * krh + 4.0 * (std::abs(C) + std::abs(qh)))) + 1e-9;
  // Sampling step: a pair of zeros of R closer than h can be missed, but such a pair (between
  // which S keeps its sign) contributes nothing to (27); sign changes of S need R's zeros apart.
  double h = wb / 48.0;
  if (tau > 0.0) h = std::min(h, M_PI / (12.0 * tau));
  const int n = static_cast<int>(std::ceil(wb / h)) + 1;
  auto R = [&](double w) { return funcR(M, kv, kr, tau, w, zeta); };
  auto S = [&](double w) { return funcS(M, kv, kr, tau, w, zeta); };
  auto scale = [&](double w) {
    return w * w + std::abs(C) + std::abs(qh) + std::abs(krh) * w + 1.0;
  };
  double w0 = 0.0, r0 = R(0.0);
  if (std::abs(r0) < 1e-12 * scale(0.0)) return -1;  // on the static boundary
  std::vector<double> rho;
  for (int i = 1; i <= n; ++i) {
    const double w1 = std::min(wb, i * h);
    const double r1 = R(w1);
    if ((r0 > 0) != (r1 > 0)) {
      double lo = w0, hi = w1, flo = r0;
      for (int it = 0; it < 48 && hi - lo > 1e-13 * (1.0 + hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = R(mid);
        if ((fm > 0) == (flo > 0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      rho.push_back(0.5 * (lo + hi));
    }
    w0 = w1;
    r0 = r1;
    if (w1 >= wb) break;
  }
  std::sort(rho.begin(), rho.end(), std::greater<double>());
  int N = 1;
  for (std::size_t k = 0; k < rho.size(); ++k) {
    const double s = S(rho[k]);
    if (std::abs(s) < 1e-9 * scale(rho[k])) return -1;  // on a dynamic boundary
    const int sgn = s > 0 ? 1 : -1;
    N += ((k + 1) % 2 == 0 ? 1 : -1) * sgn;  // (-1)^k with k = 1, 2, ...
  }
  return N;
}

}  // namespace vsc_delay
