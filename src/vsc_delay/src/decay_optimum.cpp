#include "vsc_delay/decay_optimum.h"

#include "delay_stability/max_re_minimiser.h"
#include "vsc_delay/d_subdivision.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vsc_delay {

using cd = std::complex<double>;

double rightmostRe(const PlantMatrix& M, double kv, double kr, double tau) {
  delay_stability::RootOptions opt;
  opt.count = 2;
  return delay_stability::rightmostRoots(rankOne(M, kv, kr, tau), opt).max_re;
}

namespace {

// H(lambda) = P(lambda) e^{lambda tau}; a double root of D at lambda with real gains requires
// Im H'(lambda) = 0 and Im H(lambda) - omega Re H'(lambda) = 0 (k_r = -H', q0 - lambda k_r = H).
Eigen::Vector2d pairEquations(const PlantMatrix& M, double tau, double zeta, double omega) {
  const cd lam(-zeta, omega);
  const double b0 = M.b0(), c0 = M.c0();
  const cd e = std::exp(lam * tau);
  const cd P = lam * lam - b0 * lam + c0, dP = 2.0 * lam - b0;
  const cd H = P * e, dH = (dP + tau * P) * e;
  return {dH.imag(), H.imag() - omega * dH.real()};
}

DoublePair pairGains(const PlantMatrix& M, double tau, double zeta, double omega) {
  const cd lam(-zeta, omega);
  const double b0 = M.b0(), c0 = M.c0();
  const cd e = std::exp(lam * tau);
  const cd P = lam * lam - b0 * lam + c0, dP = 2.0 * lam - b0;
  const cd H = P * e, dH = (dP + tau * P) * e;
  DoublePair d;
  d.zeta = zeta;
  d.omega = omega;
  d.kr = -dH.real();
  const double q0 = H.real() - zeta * d.kr;
  d.kv = (q0 - M.a11() * d.kr) / M.a12();
  return d;
}

// Newton on the triple-root conditions in (lambda, kv, kr).
bool polishTriple(const PlantMatrix& M, double tau, double& lam, double& kv, double& kr) {
  auto F = [&](const Eigen::Vector3d& p) {
    cd d1, d2;
    const cd d0 = characteristic21(M, p[1], p[2], tau, cd(p[0], 0.0), &d1, &d2);
    return Eigen::Vector3d(d0.real(), d1.real(), d2.real());
  };
  Eigen::Vector3d p(lam, kv, kr);
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector3d f = F(p);
    Eigen::Matrix3d J;
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-7 * (1.0 + std::abs(p[j]));
      Eigen::Vector3d pp = p, pm = p;
      pp[j] += h;
      pm[j] -= h;
      J.col(j) = (F(pp) - F(pm)) / (2 * h);
    }
    const Eigen::Vector3d dp = J.fullPivLu().solve(-f);
    if (!dp.allFinite()) return false;
    const double s = std::max(1.0, dp.norm() / (0.5 * (1.0 + p.norm())));
    p += dp / s;
    if (dp.norm() < 1e-13 * (1.0 + p.norm())) {
      lam = p[0];
      kv = p[1];
      kr = p[2];
      return true;
    }
  }
  const Eigen::Vector3d f = F(p);
  if (f.norm() < 1e-9 * (1.0 + std::abs(M.c0()))) {
    lam = p[0];
    kv = p[1];
    kr = p[2];
    return true;
  }
  return false;
}

}  // namespace

Eigen::Vector2d eq44Residual(double b0, double c0, double tau, double z, double w) {
  const double s = std::sin(tau * w) / w, c = std::cos(tau * w);
  const double e1 = s * (-b0 * z * tau + b0 - c0 * tau + 2 * z - z * z * tau + tau * w * w) +
                    c * (b0 * tau + 2 * z * tau - 2);
  const double e2 = s * (z * (b0 + z) - w * w * (b0 * tau + 2 * z * tau - 1) + c0) -
                    c * (z * (b0 + z) + c0 - w * w) * tau;
  return {e1, e2};
}

std::vector<DoublePair> solveDoublePair(const PlantMatrix& M, double tau, double omega_max) {
  if (!(tau > 0.0)) throw std::invalid_argument("solveDoublePair: tau must be > 0");
  if (!(omega_max > 0.0)) omega_max = 2.0 * M_PI / tau;
  const double zmax = 6.0 / tau + std::abs(M.b0());
  std::vector<DoublePair> out;
  const int nz = 30, nw = 30;
  for (int i = 0; i < nz; ++i) {
    for (int j = 0; j < nw; ++j) {
      Eigen::Vector2d p(zmax * (i + 0.5) / nz, omega_max * (j + 0.5) / nw);
      bool ok = false;
      for (int it = 0; it < 40; ++it) {
        const Eigen::Vector2d f = pairEquations(M, tau, p[0], p[1]);
        Eigen::Matrix2d J;
        for (int k = 0; k < 2; ++k) {
          const double h = 1e-7 * (1.0 + std::abs(p[k]));
          Eigen::Vector2d pp = p, pm = p;
          pp[k] += h;
          pm[k] -= h;
          J.col(k) =
              (pairEquations(M, tau, pp[0], pp[1]) - pairEquations(M, tau, pm[0], pm[1])) / (2 * h);
        }
        Eigen::Vector2d dp = J.fullPivLu().solve(-f);
        if (!dp.allFinite()) break;
        const double lim = 0.25 * (1.0 + p.norm());
        if (dp.norm() > lim) dp *= lim / dp.norm();
        p += dp;
        if (dp.norm() < 1e-13 * (1.0 + p.norm())) {
          ok = true;
          break;
        }
      }
      if (!ok || !(p[0] > 0.0) || !(p[1] > 1e-6) || p[1] > omega_max) continue;
      bool dup = false;
      for (const auto& d : out)
        dup = dup || (std::abs(d.zeta - p[0]) < 1e-8 * (1 + p[0]) &&
                      std::abs(d.omega - p[1]) < 1e-8 * (1 + p[1]));
      if (!dup) out.push_back(pairGains(M, tau, p[0], p[1]));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const DoublePair& a, const DoublePair& b) { return a.zeta > b.zeta; });
  return out;
}

namespace {

// The objective of optimiseDecay: the rightmost real part at the gains k = (kv, kr).
double decayObjective(const PlantMatrix& M, double tau, const Eigen::Vector2d& k) {
  if (!k.allFinite()) return std::numeric_limits<double>::infinity();
  return rightmostRe(M, k[0], k[1], tau);
}

// The best point of a 24 x 24 grid over the box of the D-curve's first lobe (zeta = 0, which
// bounds the stable region); step: the grid's cell size.
Eigen::Vector2d gridStart(const PlantMatrix& M, double tau, Eigen::Vector2d& step) {
  double kv_lo = 1e300, kv_hi = -1e300, kr_lo = 1e300, kr_hi = -1e300;
  for (int i = 1; i <= 400; ++i) {
    const Eigen::Vector2d k = dCurvePoint(M, tau, 1.5 * M_PI / tau * i / 400.0, 0.0);
    kv_lo = std::min(kv_lo, k[0]);
    kv_hi = std::max(kv_hi, k[0]);
    kr_lo = std::min(kr_lo, k[1]);
    kr_hi = std::max(kr_hi, k[1]);
  }
  const int ng = 24;
  Eigen::Vector2d best(0, 0);
  double fbest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < ng; ++i) {
    for (int j = 0; j < ng; ++j) {
      const Eigen::Vector2d k(kv_lo + (kv_hi - kv_lo) * (i + 0.5) / ng,
                              kr_lo + (kr_hi - kr_lo) * (j + 0.5) / ng);
      const double f = decayObjective(M, tau, k);
      if (f < fbest) {
        fbest = f;
        best = k;
      }
    }
  }
  step = Eigen::Vector2d((kv_hi - kv_lo) / ng, (kr_hi - kr_lo) / ng);
  return best;
}

}  // namespace

DecayOptimum optimiseDecay(const PlantMatrix& M, double tau) {
  if (!(tau > 0.0) || !std::isfinite(tau)) {
    throw std::invalid_argument(
        "optimiseDecay: the delay must be > 0 (without delay the decay rate is unbounded)");
  }
  DecayOptimum r;
  r.tau_star = tauStar(M.b0(), M.c0());
  r.formula41 = zetaMaxTripleRoot(M.b0(), M.c0(), tau);
  auto obj = [&](const Eigen::Vector2d& k) { return decayObjective(M, tau, k); };
  Eigen::Vector2d step;
  const Eigen::Vector2d best = gridStart(M, tau, step);
  // Nelder-Mead (delay_stability's), restarted once with a smaller simplex: it stalls on kinks.
  auto search = [&](const Eigen::Vector2d& x0, const Eigen::Vector2d& h) {
    auto f = [&](double kv, double kr) { return obj(Eigen::Vector2d(kv, kr)); };
    const double tol = 1e-12 * (1.0 + x0.norm());
    int evals = 0;
    const delay_stability::Vertex v =
        delay_stability::nelderMead(f, x0[0], x0[1], h[0], h[1], tol, tol, 900, evals);
    return Eigen::Vector2d(v.x, v.y);
  };
  Eigen::Vector2d k = search(best, step);
  k = search(k, 0.1 * step);
  const double f_nm = obj(k);
  r.zeta = -f_nm;
  r.kv = k[0];
  r.kr = k[1];
  r.method = "direct search";
  r.engine_max_re = f_nm;
  const double tol = 1e-4 * (1.0 + std::abs(f_nm));
  // polish 1: triple real root
  double lam = f_nm, kv = k[0], kr = k[1];
  if (polishTriple(M, tau, lam, kv, kr) && -lam > r.zeta - 1e-3 * (1.0 + r.zeta)) {
    const double chk = rightmostRe(M, kv, kr, tau);
    if (chk < lam + tol) {
      r.zeta = -lam;
      r.kv = kv;
      r.kr = kr;
      r.omega = 0.0;
      r.method = "triple real root";
      r.engine_max_re = chk;
    }
  }
  // polish 2: double complex pair (eq. 43-44). formula44 is the largest zeta of (44) whose pair is
  // the rightmost root (checked with the engine); other solutions of (44) are not an optimum.
  const auto pairs = solveDoublePair(M, tau);
  int checked = 0;
  for (const auto& p : pairs) {
    if (p.zeta < r.zeta - 0.5 * (1.0 + r.zeta) || ++checked > 8) break;  // sorted by zeta
    const double chk = rightmostRe(M, p.kv, p.kr, tau);
    if (!(chk < -p.zeta + tol)) continue;
    r.formula44 = p.zeta;
    if (p.zeta > r.zeta - 1e-9 * (1.0 + r.zeta)) {  // polished value of the same optimum or better
      r.zeta = p.zeta;
      r.kv = p.kv;
      r.kr = p.kr;
      r.omega = p.omega;
      r.method = "double complex pair";
      r.engine_max_re = chk;
    }
    break;
  }
  return r;
}

std::optional<double> tauBar(double b0, double c0) {
  const auto ts = tauStar(b0, c0);
  if (!ts) return std::nullopt;
  double lo = 1e-6 * *ts, hi = *ts * (1.0 - 1e-12);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  auto f = [&](double t) { return *zetaMaxTripleRoot(b0, c0, t); };
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-13 * *ts; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace vsc_delay
