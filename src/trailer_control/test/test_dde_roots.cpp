// Tests of the rank-one delayed root engine (dde_roots.h). Expectations are derived
// independently of the code under test: Lambert W (own Halley iteration), the closed form of
// paper 003's eq. (41) (triple real root), the eigenvalues of A + b k^T, an own determinant and
// Newton solve, the textbook full collocation, and the argument principle for the unstable count.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "trailer_control/dde_roots.h"
#include "trailer_dynamics/car_trailer_model.h"

using namespace trailer_control;
using cd = std::complex<double>;

namespace {

const double kPi = 3.14159265358979323846;

// Lambert W_k(z) by Halley's iteration on w e^w = z from the asymptotic start of branch k.
cd lambertW(cd z, int k) {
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
cd detD(const RankOneDde& s, cd lambda) {
  const int n = static_cast<int>(s.A.rows());
  Eigen::MatrixXcd M = lambda * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<cd>() -
                       std::exp(-lambda * s.tau) * (s.b * s.k.transpose()).cast<cd>();
  return M.determinant();
}

double hadamardScale(const RankOneDde& s, cd lambda) {
  const int n = static_cast<int>(s.A.rows());
  Eigen::MatrixXcd M = lambda * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<cd>() -
                       std::exp(-lambda * s.tau) * (s.b * s.k.transpose()).cast<cd>();
  double sc = 1.0;
  for (int i = 0; i < n; ++i) sc *= M.row(i).norm();
  return sc;
}

// Secant iteration on detD (no derivative from the engine).
cd ownSecant(const RankOneDde& s, cd z0) {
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
int argumentPrincipleCount(const RankOneDde& s, double R, double eps) {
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

RankOneDde trailerLoop(
    double V, double PY, double P1, double P2, double tau,
    const trailer_dynamics::CarTrailerParams& p = trailer_dynamics::CarTrailerParams::table1()) {
  const auto lin = trailer_dynamics::CarTrailerModel(p).linearise(V);
  RankOneDde s;
  s.A = lin.A;
  s.b = lin.b;
  s.k = trailer_dynamics::feedbackRow(PY, P1, P2);
  s.tau = tau;
  return s;
}

RankOneDde scalar(double a, double tau) {
  RankOneDde s;
  s.A = Eigen::MatrixXd::Zero(1, 1);
  s.b = Eigen::VectorXd::Ones(1);
  s.k = Eigen::VectorXd::Constant(1, -a);
  s.tau = tau;
  return s;
}

}  // namespace

TEST(LambertW, HalleyIsAnInverse) {
  for (int k : {0, -1, 1, -2, 3}) {
    const cd z(-0.7, 0.0);
    const cd w = lambertW(z, k);
    EXPECT_LT(std::abs(w * std::exp(w) - z), 1e-13) << k;
  }
}

// x' = -a x(t - tau): lambda tau = W_k(-a tau). Complex case (-a tau < -1/e).
TEST(DdeRoots, ScalarDelayMatchesLambertWComplex) {
  const double a = 1.0, tau = 1.0;
  std::vector<cd> expect;
  for (int k = -3; k <= 2; ++k) expect.push_back(lambertW(cd(-a * tau, 0), k) / tau);
  std::sort(expect.begin(), expect.end(), [](cd x, cd y) {
    return x.real() != y.real() ? x.real() > y.real() : x.imag() > y.imag();
  });
  RootOptions o;
  o.count = 6;
  const RootResult r = rightmostRoots(scalar(a, tau), o);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.roots.size(), 6u);
  for (int i = 0; i < 6; ++i) {  // conjugates have equal real parts: match by distance
    double best = 1e300;
    for (const cd& z : expect) best = std::min(best, std::abs(z - r.roots[i]));
    EXPECT_LT(best, 1e-10) << r.roots[i];
    EXPECT_NEAR(r.roots[i].real(), expect[i].real(), 1e-10) << i;
  }
  EXPECT_NEAR(r.max_re, expect[0].real(), 1e-10);
  EXPECT_EQ(r.unstable, 0);
}

// Two real roots W_0 and W_{-1} when -1/e < -a tau < 0.
TEST(DdeRoots, ScalarDelayMatchesLambertWReal) {
  const double a = 0.2, tau = 1.0;
  const cd w0 = lambertW(cd(-a * tau, 0), 0), wm1 = lambertW(cd(-a * tau, 0), -1);
  ASSERT_NEAR(w0.imag(), 0.0, 1e-14);
  const RootResult r = rightmostRoots(scalar(a, tau));
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.roots[0].real(), w0.real(), 1e-10);
  EXPECT_EQ(r.roots[0].imag(), 0.0);
  EXPECT_NEAR(r.roots[1].real(), wm1.real(), 1e-10);
  EXPECT_EQ(r.roots[1].imag(), 0.0);
}

// a tau = pi / 2 is the stability boundary: lambda = +-i pi / (2 tau) exactly.
TEST(DdeRoots, ScalarDelayBoundary) {
  const double tau = 0.3;
  const RootResult r = rightmostRoots(scalar(kPi / (2 * tau), tau));
  EXPECT_NEAR(r.max_re, 0.0, 1e-10);
  EXPECT_NEAR(std::abs(r.roots[0].imag()), kPi / (2 * tau), 1e-10);
}

// Paper 003, eq. (41): with b0 = tr A < 0, c0 = det A > 0, tau < tau*, the optimal gains give a
// triple real root at -zeta_max. The gains follow from D = D' = D'' = 0 (derived by hand):
//   k_r = e^{s tau} (2 - tau^2 P(s)) / (2 tau),  p = e^{s tau} P(s) + k_r s,  k_v = (p - a11
//   k_r)/a12
// with P(s) = s^2 - b0 s + c0, s = -zeta_max.
TEST(DdeRoots, TwoStateTripleRootOfEq41) {
  // Understeer bicycle (paper 003, Tables 1-2, linear tyres) at u = 15 m/s, eq. (13).
  const double m = 1475, Iz = 2400, a = 1.206, bb = 1.434, Cf = 121778, Cr = 105810, u = 15;
  Eigen::Matrix2d A;
  A << -(Cf + Cr) / (m * u), -(u + (Cf * a - Cr * bb) / (m * u)), -(Cf * a - Cr * bb) / (Iz * u),
      -(Cf * a * a + Cr * bb * bb) / (Iz * u);
  const double b0 = A.trace(), c0 = A.determinant();
  const double tau = 0.1;
  ASSERT_LT(tau, 4.0 / std::sqrt(8 * c0 - 2 * b0 * b0));  // eq. (42)
  const double zeta = (-tau * b0 + 4 - std::sqrt(tau * tau * (b0 * b0 - 4 * c0) + 8)) / (2 * tau);
  const double s = -zeta, P = s * s - b0 * s + c0;
  const double kr = std::exp(s * tau) * (2 - tau * tau * P) / (2 * tau);
  const double p = std::exp(s * tau) * P + kr * s;
  const double kv = (p - A(0, 0) * kr) / A(0, 1);
  RankOneDde sys;
  sys.A = A;
  sys.b = Eigen::Vector2d(0, 1);
  sys.k = Eigen::Vector2d(kv, -kr);
  sys.tau = tau;
  // D and its first two derivatives vanish at s (own determinant, central differences).
  const double h = 1e-3;
  const double d0 = detD(sys, s).real();
  const double d1 = (detD(sys, s + h).real() - detD(sys, s - h).real()) / (2 * h);
  const double d2 = (detD(sys, s + h).real() - 2 * d0 + detD(sys, s - h).real()) / (h * h);
  const double scale = std::abs(detD(sys, s + 1.0));
  EXPECT_LT(std::abs(d0) / scale, 1e-12);
  EXPECT_LT(std::abs(d1) / scale, 1e-5);
  EXPECT_LT(std::abs(d2) / scale, 1e-4);
  const RootResult r = rightmostRoots(sys);
  ASSERT_GE(r.roots.size(), 4u);
  // A triple root is split by rounding by ~eps^(1/3) |s|: the three roots lie within
  // 1e-5 (1 + |s|) of s and their mean (well conditioned) within 1e-9 (1 + |s|); the fourth is
  // clearly left (dominancy).
  const cd mean = (r.roots[0] + r.roots[1] + r.roots[2]) / 3.0;
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(r.roots[i] - s), 1e-5 * (1 - s)) << r.roots[i];
  EXPECT_NEAR(mean.real(), s, 1e-9 * (1 - s));
  EXPECT_NEAR(mean.imag(), 0.0, 1e-9);
  EXPECT_LT(r.roots[3].real(), s - 0.5);
  EXPECT_NEAR(r.max_re, s, 1e-5 * (1 - s));
}

TEST(DdeRoots, NoDelayEqualsEigenvaluesOfClosedLoop) {
  for (double V : {-1.0, -3.0, 2.0}) {
    const RankOneDde s = trailerLoop(V, -0.6566, 6.182, 10.0, 0.0);
    const Eigen::MatrixXd Acl = s.A + s.b * s.k.transpose();
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(Acl.cast<cd>());
    std::vector<cd> ev(es.eigenvalues().data(), es.eigenvalues().data() + 6);
    std::sort(ev.begin(), ev.end(), [](cd x, cd y) { return x.real() > y.real(); });
    RootOptions o;
    o.count = 6;
    const RootResult r = rightmostRoots(s, o);
    ASSERT_EQ(r.roots.size(), 6u);
    for (int i = 0; i < 6; ++i) {
      // match each engine root to the nearest eigenvalue
      double best = 1e300;
      for (const cd& z : ev) best = std::min(best, std::abs(z - r.roots[i]));
      EXPECT_LT(best, 1e-9 * (1 + std::abs(r.roots[i]))) << V << " " << r.roots[i];
    }
    EXPECT_NEAR(r.max_re, ev[0].real(), 1e-9);
  }
}

TEST(DdeRoots, DelayedRootsSatisfyCharacteristicEquationAndOwnNewton) {
  struct C {
    double V, PY, P1, P2, tau;
  };
  for (const C c : {C{-1, -0.6566, 6.182, 10, 0.1}, C{-1, -1.5, 12, 10, 0.2},
                    C{-3, -0.5, 8, 30, 0.05}, C{-1, -2.5, -2, 10, 0.3}}) {
    const RankOneDde s = trailerLoop(c.V, c.PY, c.P1, c.P2, c.tau);
    RootOptions o;
    o.count = 6;
    const RootResult r = rightmostRoots(s, o);
    ASSERT_TRUE(r.converged);
    for (const cd& z : r.roots) {
      EXPECT_LT(std::abs(detD(s, z)) / hadamardScale(s, z), 1e-10) << z;
      // the engine's own D agrees with Eigen's determinant
      EXPECT_LT(std::abs(characteristic(s, z) - detD(s, z)), 1e-9 * hadamardScale(s, z));
      for (const cd& d : {cd(1e-3, 0), cd(0, 1e-3), cd(-7e-4, 7e-4)}) {
        const cd back = ownSecant(s, z + d * (1.0 + std::abs(z)));
        EXPECT_LT(std::abs(back - z), 1e-9 * (1 + std::abs(z))) << z << " from " << d;
      }
    }
  }
}

TEST(DdeRoots, CharacteristicDerivativeMatchesDifferences) {
  const RankOneDde s = trailerLoop(-1, -0.8, 7, 10, 0.15);
  for (const cd z : {cd(-0.3, 0.4), cd(1.0, -2.0), cd(-5.0, 10.0)}) {
    cd d;
    characteristic(s, z, &d);
    const double h = 1e-5 * (1 + std::abs(z));
    const cd fd = (detD(s, z + h) - detD(s, z - h)) / (2 * h);
    EXPECT_LT(std::abs(d - fd), 1e-6 * std::abs(fd) + 1e-9) << z;
  }
}

// The textbook n(N+1) matrix contains the rank-one (n+N) spectrum; the rest are the n-1 copies of
// the eigenvalues of the Dirichlet-bounded differentiation block.
TEST(DdeRoots, FullCollocationContainsRankOneSpectrum) {
  const RankOneDde s = trailerLoop(-1, -0.6566, 6.182, 10, 0.1);
  const int N = 14;
  const Eigen::VectorXcd small = rankOneCollocationMatrix(s, N).eigenvalues();
  const Eigen::VectorXcd full =
      fullCollocationMatrix(s.A, s.b * s.k.transpose(), s.tau, N).eigenvalues();
  EXPECT_EQ(full.size(), 6 * (N + 1));
  for (int i = 0; i < small.size(); ++i) {
    double best = 1e300;
    for (int j = 0; j < full.size(); ++j) best = std::min(best, std::abs(full[j] - small[i]));
    EXPECT_LT(best, 1e-6 * (1 + std::abs(small[i]))) << small[i];
  }
  const RootResult a = rightmostRoots(s), b = rightmostRootsFull(s);
  ASSERT_TRUE(a.converged && b.converged);
  for (std::size_t i = 0; i < a.roots.size(); ++i)
    EXPECT_LT(std::abs(a.roots[i] - b.roots[i]), 1e-10 * (1 + std::abs(a.roots[i])));
}

TEST(DdeRoots, ConvergedAgainstManyNodes) {
  for (double tau : {0.02, 0.1, 0.3, 0.6}) {
    const RankOneDde s = trailerLoop(-1, -1.0, 9.0, 10, tau);
    RootOptions ref;
    ref.nodes = 120;
    const RootResult r = rightmostRoots(s), rr = rightmostRoots(s, ref);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.max_re, rr.max_re, 1e-9) << tau;
  }
}

TEST(DdeRoots, UnstableCountMatchesArgumentPrinciple) {
  struct C {
    double PY, P1, P2, tau;
  };
  for (const C c : {C{-0.6566, 6.182, 10, 0.1}, C{-0.6566, 6.182, 10, 0.0}, C{-1.5, 12, 10, 0.4},
                    C{0.5, 6, 10, 0.1}, C{-2.5, -3, 10, 0.2}, C{-1, 40, 10, 0.3}}) {
    const RankOneDde s = trailerLoop(-1, c.PY, c.P1, c.P2, c.tau);
    const double R = s.A.norm() + s.b.norm() * s.k.norm() + 1.0;
    const int expect = argumentPrincipleCount(s, R, 1e-7);
    EXPECT_EQ(unstableRootCount(s), expect) << c.PY << " " << c.P1 << " tau " << c.tau;
    EXPECT_EQ(rightmostRoots(s).unstable, expect) << c.PY << " " << c.P1 << " tau " << c.tau;
  }
  // The scalar equation beyond its boundary: a tau > pi/2 gives one unstable pair.
  const RankOneDde sc = scalar(2.0, 1.0);
  EXPECT_EQ(argumentPrincipleCount(sc, 3.5, 1e-7), 2);
  EXPECT_EQ(unstableRootCount(sc), 2);
}

// Static boundary: at P_Y = 0 the lateral position is not fed back and lambda = 0 is a root for
// any P_psi1, P_psi2 and delay (its column of lambda I - A - B e^{-lambda tau} vanishes at 0).
TEST(DdeRoots, ZeroRootOnStaticBoundary) {
  for (double P1 : {-3.0, 2.0, 8.0})
    for (double P2 : {5.0, 10.0, 40.0})
      for (double tau : {0.0, 0.1}) {
        const RankOneDde s = trailerLoop(-1, 0.0, P1, P2, tau);
        EXPECT_EQ(std::abs(detD(s, 0.0)), 0.0);
        RootOptions o;
        o.count = 12;
        const RootResult r = rightmostRoots(s, o);
        double best = 1e300;
        for (const cd& z : r.roots) best = std::min(best, std::abs(z));
        EXPECT_LT(best, 1e-9) << P1 << " " << P2 << " " << tau;
        EXPECT_GE(r.max_re, -1e-9);
      }
}

TEST(DdeRoots, RejectsBadInput) {
  RankOneDde s = scalar(1.0, 1.0);
  s.tau = -0.1;
  EXPECT_THROW(rightmostRoots(s), std::invalid_argument);
  s.tau = std::nan("");
  EXPECT_THROW(rightmostRoots(s), std::invalid_argument);
  s = scalar(1.0, 1.0);
  s.k = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(rightmostRoots(s), std::invalid_argument);
  s = scalar(1.0, 1.0);
  s.A(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(rightmostRoots(s), std::invalid_argument);
  s = scalar(1.0, 1.0);
  RootOptions o;
  o.count = 0;
  EXPECT_THROW(rightmostRoots(s, o), std::invalid_argument);
}
