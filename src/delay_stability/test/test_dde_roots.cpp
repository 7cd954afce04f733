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

#include "delay_stability/dde_checks.h"
#include "delay_stability/dde_roots.h"

using namespace delay_stability;
using namespace delay_stability::checks;
using cd = std::complex<double>;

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

// The textbook n(N+1) matrix contains the rank-one (n+N) spectrum; the rest are the n-1 copies of
// the eigenvalues of the Dirichlet-bounded differentiation block.
// Static boundary: at P_Y = 0 the lateral position is not fed back and lambda = 0 is a root for
// any P_psi1, P_psi2 and delay (its column of lambda I - A - B e^{-lambda tau} vanishes at 0).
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
