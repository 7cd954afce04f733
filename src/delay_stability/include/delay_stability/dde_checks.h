// Independent checks of the rank-one root engine, for the tests of delay_stability and of the
// packages that use it (header-only): Lambert W, an own determinant D(lambda) by
// Eigen, the Hadamard scale, an own secant solve and the argument principle for the unstable
// count. None of them calls the engine.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "delay_stability/dde_roots.h"
#include "delay_stability/multi_delay_dde.h"

namespace delay_stability {
namespace checks {

using cd = std::complex<double>;

const double kPi = 3.14159265358979323846;

// Lambert W_k(z) by Halley's iteration on w e^w = z from the asymptotic start of branch k.
inline cd lambertW(cd z, int k) {
  cd w;
  if (k == 0 && std::abs(z + std::exp(-1.0)) < 1.0) {
    const cd p = std::sqrt(2.0 * (std::exp(1.0) * z + 1.0));
    w = -1.0 + p - p * p / 3.0;
  } else if (k == 0) {
    w = std::log(1.0 + z);
  } else {
    const cd L1 = std::log(z) + cd(0, 2 * kPi * k);
    w = L1 - std::log(L1);
  }
  for (int i = 0; i < 100; ++i) {
    const cd e = std::exp(w);
    const cd f = w * e - z;
    const cd d = e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0);
    const cd step = f / d;
    w -= step;
    if (std::abs(step) < 1e-15 * (1.0 + std::abs(w))) break;
  }
  return w;
}

// det(lambda I - A - e^{-lambda tau} b k^T) by Eigen (independent of the engine's LU).
inline cd detD(const RankOneDde& s, cd lambda) {
  const int n = static_cast<int>(s.A.rows());
  Eigen::MatrixXcd M = lambda * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<cd>() -
                       std::exp(-lambda * s.tau) * (s.b * s.k.transpose()).cast<cd>();
  return M.determinant();
}

inline double hadamardScale(const RankOneDde& s, cd lambda) {
  const int n = static_cast<int>(s.A.rows());
  Eigen::MatrixXcd M = lambda * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<cd>() -
                       std::exp(-lambda * s.tau) * (s.b * s.k.transpose()).cast<cd>();
  double sc = 1.0;
  for (int i = 0; i < n; ++i) sc *= M.row(i).norm();
  return sc;
}

// Secant iteration on detD (no derivative from the engine).
inline cd ownSecant(const RankOneDde& s, cd z0) {
  cd a = z0, b = z0 * (1.0 + 1e-6) + 1e-6;
  cd fa = detD(s, a), fb = detD(s, b);
  for (int i = 0; i < 200; ++i) {
    if (fb == fa) break;
    const cd c = b - fb * (b - a) / (fb - fa);
    a = b;
    fa = fb;
    b = c;
    fb = detD(s, b);
    if (std::abs(b - a) < 1e-14 * (1.0 + std::abs(b))) break;
  }
  return b;
}

// Zeros of D with Re > eps inside |lambda| < R, by the winding number of D along the boundary of
// the half disc (adaptive steps keep each change of arg below 0.3 rad).
inline int argumentPrincipleCount(const RankOneDde& s, double R, double eps) {
  auto path = [&](double t) -> cd {  // t in [0, 3]: segment up the line Re = eps, then arc
    if (t <= 1.0) return cd(eps, -R + 2.0 * R * t);
    const double th = kPi / 2 - kPi * (t - 1.0) / 2.0;
    return cd(eps, 0) + R * std::exp(cd(0, th));
  };
  double total = 0.0, t = 0.0;
  cd prev = detD(s, path(0.0));
  double h = 1e-4;
  while (t < 3.0) {
    double tn = std::min(3.0, t + h);
    cd cur = detD(s, path(tn));
    double d = std::arg(cur / prev);
    while (std::abs(d) > 0.3 && h > 1e-12) {
      h *= 0.5;
      tn = std::min(3.0, t + h);
      cur = detD(s, path(tn));
      d = std::arg(cur / prev);
    }
    total += d;
    t = tn;
    prev = cur;
    if (std::abs(d) < 0.05) h *= 1.5;
  }
  return static_cast<int>(std::lround(-total / (2 * kPi)));  // the path runs clockwise
}

// x' = -a x(t - tau) (one state).
inline RankOneDde scalar(double a, double tau) {
  RankOneDde s;
  s.A = Eigen::MatrixXd::Zero(1, 1);
  s.b = Eigen::VectorXd::Ones(1);
  s.k = Eigen::VectorXd::Constant(1, -a);
  s.tau = tau;
  return s;
}

// x' = a x(t) + b x(t - tau) (one state) for the several-delay engine.
inline MultiDelayDde scalarMultiDelay(double a, double b, double tau) {
  MultiDelayDde s;
  s.A0 = Eigen::MatrixXd::Constant(1, 1, a);
  DelayTerm t;
  t.tau = tau;
  t.A = Eigen::MatrixXd::Constant(1, 1, b);
  s.terms.push_back(t);
  return s;
}

// How far the roots `want` are from the set `got`: max over want of min over got of
// |g - w| / (1 + |w|) (infinity when got is empty). Conjugates may come in either order.
inline double rootSetMismatch(const std::vector<cd>& want, const std::vector<cd>& got) {
  double worst = 0.0;
  for (const cd& w : want) {
    double best = std::numeric_limits<double>::infinity();
    for (const cd& g : got) best = std::min(best, std::abs(g - w));
    worst = std::max(worst, best / (1.0 + std::abs(w)));
  }
  return worst;
}

}  // namespace checks
}  // namespace delay_stability
