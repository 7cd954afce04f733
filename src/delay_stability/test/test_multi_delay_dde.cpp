// Tests of the multi-delay low-rank engine (multi_delay_dde.h). Expectations are derived
// independently of the code under test: Lambert W (Halley's iteration of dde_checks.h, checked
// here by w e^w = z), the rank-one engine of dde_roots.h, the textbook full collocation, the
// closed form of the decoupled nilpotent case, and determinants computed here by Eigen from the
// matrices directly.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/dde_checks.h"
#include "delay_stability/dde_roots.h"
#include "delay_stability/eigenvalues.h"
#include "delay_stability/multi_delay_dde.h"

using namespace delay_stability;
using cd = std::complex<double>;

namespace {

bool byRe(const cd& x, const cd& y) {
  return x.real() != y.real() ? x.real() > y.real() : x.imag() > y.imag();
}

// Every root of `got` is within tol (1 + |z|) of one of `want` and vice versa.
void expectSameSet(const std::vector<cd>& got, const std::vector<cd>& want, double tol,
                   const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (const cd& z : got) {
    double best = 1e300;
    for (const cd& w : want) best = std::min(best, std::abs(z - w));
    EXPECT_LE(best, tol * (1.0 + std::abs(z))) << what << ": got " << z;
  }
  for (const cd& w : want) {
    double best = 1e300;
    for (const cd& z : got) best = std::min(best, std::abs(z - w));
    EXPECT_LE(best, tol * (1.0 + std::abs(w))) << what << ": missing " << w;
  }
}

// M(lambda) built here from the matrices (independent of characteristicMatrix).
Eigen::MatrixXcd charMatrix(const Eigen::MatrixXd& A0, const std::vector<Eigen::MatrixXd>& A,
                            const std::vector<double>& tau, cd lambda) {
  const Eigen::Index n = A0.rows();
  Eigen::MatrixXcd M = lambda * Eigen::MatrixXcd::Identity(n, n) - A0.cast<cd>();
  for (std::size_t k = 0; k < A.size(); ++k) M -= std::exp(-lambda * tau[k]) * A[k].cast<cd>();
  return M;
}

// |det M| / prod_i ||row_i(M)|| (Hadamard-scaled, in [0, 1]; 0 at a root).
double hadamardResidual(const Eigen::MatrixXcd& M) {
  double scale = 1.0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) scale *= M.row(i).norm();
  return std::abs(M.determinant()) / scale;
}

}  // namespace

// x' = a x + b x(t - tau): lambda = a + W_k(b tau e^{-a tau}) / tau.
TEST(MultiDelayDde, ScalarMatchesLambertW) {
  const double as[] = {-1.0, 0.0, 0.5, -2.0, 0.3};
  const double bs[] = {-1.0, -2.0, 0.5, 1.5, -0.3};
  const double taus[] = {0.1, 0.5, 1.0, 3.0, 20.0};
  int points = 0, tau20 = 0;
  for (int i = 0; i < 25; ++i) {
    const double a = as[i % 5], b = bs[(i / 5) % 5], tau = taus[(i + i / 5) % 5];
    const cd z(b * tau * std::exp(-a * tau), 0.0);
    if (std::abs(z + std::exp(-1.0)) < 1e-3) continue;  // the double root is left out
    std::vector<cd> all;
    for (int k = -12; k <= 12; ++k) {
      const cd w = checks::lambertW(z, k);
      ASSERT_LE(std::abs(w * std::exp(w) - z), 1e-14 * std::max(1.0, std::abs(z))) << k;
      all.push_back(a + w / tau);
    }
    for (std::size_t p = 0; p < all.size(); ++p)  // every branch converged to its own root
      for (std::size_t q = p + 1; q < all.size(); ++q)
        ASSERT_GT(std::abs(all[p] - all[q]), 1e-6) << "branches " << p << ", " << q;
    std::sort(all.begin(), all.end(), byRe);
    MultiDelayOptions o;
    o.count = 6;
    const MultiDelayResult r = rightmostRoots(checks::scalarMultiDelay(a, b, tau), o);
    const std::string what =
        "a=" + std::to_string(a) + " b=" + std::to_string(b) + " tau=" + std::to_string(tau);
    ASSERT_TRUE(r.converged) << what;
    // Conjugates with equal real parts at the cut: the set of the 6 is then ambiguous, compare 5.
    std::size_t m = 6;
    if (std::abs(all[5].real() - all[6].real()) < 1e-9) m = 5;
    expectSameSet(std::vector<cd>(r.roots.begin(), r.roots.begin() + m),
                  std::vector<cd>(all.begin(), all.begin() + m), 1e-10, what);
    EXPECT_LE(r.residual, 1e-12) << what;
    EXPECT_EQ(r.ranks, std::vector<int>{1});
    ++points;
    if (tau == 20.0) ++tau20;
  }
  EXPECT_GE(points, 20);
  EXPECT_GE(tau20, 3);
  RecordProperty("lambert_points", points);
}

namespace {

// A hand-made stable 6-state loop with a rank-one delayed feedback (the shape of the car-trailer
// closed loop: a chain of integrators with lateral dynamics).
RankOneDde sixState(double tau) {
  RankOneDde s;
  s.A = Eigen::MatrixXd::Zero(6, 6);
  s.A << -2.0, 0.5, 0, 0, 0, 0,  //
      1.0, -0.3, 0.2, 0, 0, 0,   //
      0, 1.0, 0, 0, 0, 0,        //
      0, 0, 1.0, 0, 0.4, 0,      //
      0, 0, 0, 0, -1.5, 0.7,     //
      0, 0, 0, 1.0, 0, -0.2;
  s.b = (Eigen::VectorXd(6) << 1.0, 0.0, 0.0, 0.0, 0.5, 0.0).finished();
  s.k = (Eigen::VectorXd(6) << -3.0, -4.0, -2.5, -0.5, -1.0, -0.2).finished();
  s.tau = tau;
  return s;
}

// The 2-state loop of paper 003 (understeer bicycle, linear tyres, u = 15 m/s).
RankOneDde twoState(double tau) {
  const double ms = 1475, Iz = 2400, a = 1.206, b = 1.434, Cf = 121778, Cr = 105810, u = 15;
  RankOneDde s;
  s.A = Eigen::MatrixXd(2, 2);
  s.A << -(Cf + Cr) / (ms * u), -(u + (Cf * a - Cr * b) / (ms * u)), -(Cf * a - Cr * b) / (Iz * u),
      -(Cf * a * a + Cr * b * b) / (Iz * u);
  s.b = Eigen::Vector2d(0, 1);
  s.k = Eigen::Vector2d(20.0, -5.0);
  s.tau = tau;
  return s;
}

MultiDelayDde asMulti(const RankOneDde& s, bool factored) {
  MultiDelayDde m;
  m.A0 = s.A;
  DelayTerm t;
  t.tau = s.tau;
  if (factored) {
    t.B = s.b;
    t.C = s.k.transpose();
  } else {
    t.A = s.b * s.k.transpose();
  }
  m.terms.push_back(t);
  return m;
}

}  // namespace

TEST(MultiDelayDde, RankOneEquivalence) {
  for (const RankOneDde& s :
       {sixState(0.1), sixState(0.3), sixState(1.0), twoState(0.2), twoState(0.05)}) {
    RootOptions o1;
    o1.count = 6;
    const RootResult ref = rightmostRoots(s, o1);
    ASSERT_TRUE(ref.converged) << s.tau;
    for (bool factored : {true, false}) {
      MultiDelayOptions o;
      o.count = 6;
      const MultiDelayResult r = rightmostRoots(asMulti(s, factored), o);
      ASSERT_TRUE(r.converged) << s.tau;
      EXPECT_EQ(r.ranks, std::vector<int>{1});
      EXPECT_EQ(r.size, s.A.rows() + r.nodes_used);
      ASSERT_EQ(r.roots.size(), ref.roots.size());
      expectSameSet(r.roots, ref.roots, 1e-9, "n=" + std::to_string(s.A.rows()));
      EXPECT_NEAR(r.max_re, ref.max_re, 1e-9 * (1.0 + std::abs(ref.roots[0])));
      EXPECT_EQ(r.unstable, ref.unstable);
    }
  }
}

namespace {

// A 4-state system with two or three delays, rank-2 delayed terms.
struct Multi {
  MultiDelayDde sys;
  std::vector<Eigen::MatrixXd> A;
  std::vector<double> tau;
};

Multi threeDelays(int K) {
  Multi m;
  m.sys.A0 = Eigen::MatrixXd(4, 4);
  m.sys.A0 << -1.0, 0.4, 0.0, 0.1,  //
      -0.3, -0.8, 0.5, 0.0,         //
      0.0, 0.2, -1.2, 0.3,          //
      0.1, 0.0, -0.4, -0.6;
  const double taus[] = {0.3, 0.7, 1.1};
  for (int k = 0; k < K; ++k) {
    Eigen::MatrixXd B(4, 2), C(2, 4);
    B << 0.3, 0.0, -0.2 * k, 0.4, 0.1, -0.3, 0.0, 0.2;
    C << 1.0, 0.5, 0.0, -0.3 * k, 0.0, 0.2, 1.0, 0.4;
    DelayTerm t;
    t.tau = taus[k];
    if (k == 1) {
      t.B = B;
      t.C = C;
    } else {
      t.A = B * C;
    }
    m.sys.terms.push_back(t);
    m.A.push_back(B * C);
    m.tau.push_back(taus[k]);
  }
  return m;
}

}  // namespace

TEST(MultiDelayDde, SeveralDelaysAgreeWithFullCollocation) {
  for (int K : {2, 3}) {
    const Multi m = threeDelays(K);
    MultiDelayOptions o;
    o.count = 8;
    const MultiDelayResult r = rightmostRoots(m.sys, o);
    ASSERT_TRUE(r.converged) << K;
    EXPECT_EQ(r.ranks, std::vector<int>(K, 2));
    EXPECT_EQ(r.delays, std::vector<double>(m.tau.begin(), m.tau.end()));
    ASSERT_EQ(r.roots.size(), 8u);
    int size = 4;
    for (int k = 0; k < K; ++k) size += 2 * r.nodes[k];
    EXPECT_EQ(r.size, size);
    MultiDelayOptions of = o;
    of.nodes = 60;  // high N
    const MultiDelayResult f = rightmostRootsFull(m.sys, of);
    ASSERT_TRUE(f.converged) << K;
    EXPECT_EQ(f.size, 4 * (f.nodes_used + 1));
    expectSameSet(r.roots, f.roots, 1e-9, "K=" + std::to_string(K));
    for (const cd& z : r.roots) {
      EXPECT_LT(hadamardResidual(charMatrix(m.sys.A0, m.A, m.tau, z)), 1e-11) << z;
      EXPECT_LT(relativeResidual(m.sys, z), 1e-12) << z;
    }
  }
}

// 40 pseudo-random systems (2..6 states, 1..3 delays in [0.05, 10] s, rank 1 or 2, factors given
// or found): the low-rank engine agrees with the full collocation, every root with a small
// determinant computed here.
TEST(MultiDelayDde, RandomSystemsAgreeWithFullCollocation) {
  std::mt19937 gen(7);
  auto u = [&gen] { return 2.0 * static_cast<double>(gen()) / 4294967295.0 - 1.0; };
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 5, K = 1 + trial % 3;
    Multi m;
    m.sys.A0 = Eigen::MatrixXd::NullaryExpr(n, n, u) - Eigen::MatrixXd::Identity(n, n);
    for (int k = 0; k < K; ++k) {
      const int r = 1 + (trial + k) % 2;
      DelayTerm t;
      t.tau = 0.05 + 5.0 * (1.0 + u());
      const Eigen::MatrixXd B = 2.0 * Eigen::MatrixXd::NullaryExpr(n, r, u);
      const Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(r, n, u);
      if (trial % 4 == 0) {
        t.A = B * C;
      } else {
        t.B = B;
        t.C = C;
      }
      m.sys.terms.push_back(t);
      m.A.push_back(B * C);
      m.tau.push_back(t.tau);
    }
    MultiDelayOptions o;
    o.count = 6;
    const MultiDelayResult a = rightmostRoots(m.sys, o), f = rightmostRootsFull(m.sys, o);
    ASSERT_TRUE(a.converged && f.converged) << trial;
    expectSameSet(a.roots, f.roots, 1e-9, "trial " + std::to_string(trial));
    for (const cd& z : a.roots)
      EXPECT_LT(hadamardResidual(charMatrix(m.sys.A0, m.A, m.tau, z)), 1e-10) << trial << " " << z;
  }
}

TEST(MultiDelayDde, EqualDelaysAreMergedAndRanksFound) {
  const Multi m = threeDelays(3);
  MultiDelayDde s = m.sys;
  // Split the first term into two halves at the same delay, and add a zero term.
  DelayTerm half = s.terms[0];
  half.A *= 0.5;
  s.terms[0] = half;
  s.terms.push_back(half);
  DelayTerm zero;
  zero.tau = 2.0;
  zero.A = Eigen::MatrixXd::Zero(4, 4);
  s.terms.push_back(zero);
  MultiDelayOptions o;
  o.count = 8;
  const MultiDelayResult a = rightmostRoots(m.sys, o), b = rightmostRoots(s, o);
  ASSERT_TRUE(b.converged);
  EXPECT_EQ(b.delays, a.delays);
  EXPECT_EQ(b.ranks, a.ranks);
  expectSameSet(b.roots, a.roots, 1e-10, "merged");
}

namespace {

// x' = A0 x + N x(t - 20) with the nilpotent N = [[0, 1], [0, 0]].
MultiDelayDde nilpotent(const Eigen::MatrixXd& A0) {
  MultiDelayDde s;
  s.A0 = A0;
  DelayTerm t;
  t.tau = 20.0;
  t.A = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, 0.0, 0.0).finished();
  s.terms.push_back(t);
  return s;
}

}  // namespace

// A long delay through a nilpotent coupling, decoupled: x1' = -x1 + 0.5 x2 + x2(t - 20),
// x2' = -2 x2. D(lambda) = (lambda + 1)(lambda + 2): the spectrum is {-1, -2}, while the
// collocated history of x2 has eigenvalues right of -1 that are no roots.
TEST(MultiDelayDde, NilpotentDecoupledRejectsSpuriousRoots) {
  const MultiDelayDde s = nilpotent((Eigen::MatrixXd(2, 2) << -1.0, 0.5, 0.0, -2.0).finished());
  const std::vector<DelayBlock> blocks = factorDelays(s);
  ASSERT_EQ(blocks.size(), 1u);
  const std::vector<int> N = chooseMultiNodes(s.A0, blocks);
  const Eigen::VectorXcd ev = eigenvaluesOf(lowRankCollocationMatrix(s.A0, blocks, N));
  int spurious = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev[i].real() > -1.0 + 1e-6 && std::abs((ev[i] + 1.0) * (ev[i] + 2.0)) > 0.1) ++spurious;
  EXPECT_GT(spurious, 0);  // the hazard exists
  for (bool full : {false, true}) {
    MultiDelayOptions o;
    o.count = 6;
    const MultiDelayResult r = full ? rightmostRootsFull(s, o) : rightmostRoots(s, o);
    ASSERT_TRUE(r.converged) << full;
    expectSameSet(r.roots, {cd(-1.0, 0.0), cd(-2.0, 0.0)}, 1e-12, full ? "full" : "low rank");
    EXPECT_GT(r.rejected, 0);
    EXPECT_EQ(r.unstable, 0);
  }
}

// Coupled: x1' = -x1 + x2(t - 20), x2' = x1 - 2 x2: D = (lambda + 1)(lambda + 2) - e^{-20 lambda}.
TEST(MultiDelayDde, NilpotentCoupledLongDelay) {
  const MultiDelayDde s = nilpotent((Eigen::MatrixXd(2, 2) << -1.0, 0.0, 1.0, -2.0).finished());
  auto f = [](cd l) { return (l + 1.0) * (l + 2.0) - std::exp(-20.0 * l); };
  // The real root in (-0.05, 0) by bisection (f(-0.05) < 0 < f(0)).
  double lo = -0.05, hi = 0.0;
  ASSERT_LT(f(lo).real(), 0.0);
  ASSERT_GT(f(hi).real(), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid).real() < 0.0 ? lo : hi) = mid;
  }
  MultiDelayOptions o;
  o.count = 6;
  const MultiDelayResult r = rightmostRoots(s, o);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.roots.size(), 6u);
  bool realFound = false;
  for (const cd& z : r.roots) {
    const cd l1 = z + 1.0, l2 = z + 2.0, e = std::exp(-20.0 * z);
    EXPECT_LT(std::abs(f(z)) / (std::abs(l1 * l2) + std::abs(e)), 1e-12) << z;
    if (std::abs(z - cd(lo, 0.0)) < 1e-10) realFound = true;
  }
  EXPECT_TRUE(realFound) << lo;
  MultiDelayOptions of = o;
  of.nodes = 120;
  const MultiDelayResult full = rightmostRootsFull(s, of);
  ASSERT_TRUE(full.converged);
  expectSameSet(r.roots, full.roots, 1e-10, "coupled nilpotent");
}

// Convergence needs a change of N: capped at max_nodes = 8 (the scalar case below chooses 25),
// no second node count is left and the result is not converged; a fixed N gets its check level.
TEST(MultiDelayDde, ConvergenceNeedsAChangeOfN) {
  const MultiDelayDde s = checks::scalarMultiDelay(-2.0, 1.5, 20.0);
  MultiDelayOptions o;
  o.max_nodes = 8;
  const MultiDelayResult capped = rightmostRoots(s, o);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.nodes_used, 8);
  o.max_nodes = 200;
  o.nodes = 40;
  const MultiDelayResult fixed = rightmostRoots(s, o);
  EXPECT_TRUE(fixed.converged);
  EXPECT_EQ(fixed.nodes_used, 40 + 40 / 4 + 2);
  o.nodes = 0;
  const MultiDelayResult adaptive = rightmostRoots(s, o);
  ASSERT_TRUE(adaptive.converged);
  expectSameSet(fixed.roots, adaptive.roots, 1e-10, "fixed N");
}

TEST(MultiDelayDde, NoDelayIsTheEigenvaluesOfA0) {
  MultiDelayDde s;
  s.A0 = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, -4.0, -1.0).finished();
  const MultiDelayResult r = rightmostRoots(s);
  ASSERT_TRUE(r.converged);
  const cd l(-0.5, std::sqrt(15.0) / 2.0);
  expectSameSet(r.roots, {l, std::conj(l)}, 1e-12, "no delay");
  EXPECT_EQ(r.nodes_used, 0);
}

namespace {

void expectInvalid(const MultiDelayDde& s, const std::string& fragment) {
  try {
    rightmostRoots(s);
    ADD_FAILURE() << "no error for " << fragment;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(MultiDelayDde, BadInputIsNamed) {
  const MultiDelayDde good = checks::scalarMultiDelay(-1.0, 0.5, 1.0);
  MultiDelayDde s = good;
  s.A0 = Eigen::MatrixXd::Zero(2, 3);
  expectInvalid(s, "A0 is 2 x 3, must be square");
  s = good;
  s.terms[0].A = Eigen::MatrixXd::Zero(2, 2);
  expectInvalid(s, "terms[0].A is 2 x 2, must be 1 x 1");
  for (double tau : {0.0, -0.5, std::nan("")}) {
    s = good;
    s.terms[0].tau = tau;
    expectInvalid(s, "a delay must be finite and > 0");
  }
  s = good;
  s.terms[0].A(0, 0) = std::numeric_limits<double>::infinity();
  expectInvalid(s, "must be finite");
  s = good;
  s.A0(0, 0) = std::nan("");
  expectInvalid(s, "A0: the entries must be finite");
  s = good;
  s.terms[0].B = Eigen::MatrixXd::Ones(1, 1);
  s.terms[0].C = Eigen::MatrixXd::Ones(1, 1);
  expectInvalid(s, "not both");
  s = good;
  s.terms[0].A.resize(0, 0);
  expectInvalid(s, "has no matrix");
  s.terms[0].B = Eigen::MatrixXd::Ones(1, 2);
  s.terms[0].C = Eigen::MatrixXd::Ones(1, 1);
  expectInvalid(s, "with the same r >= 1");
  MultiDelayOptions o;
  o.count = 0;
  EXPECT_THROW(rightmostRoots(good, o), std::invalid_argument);
}

// eigenvaluesOnly (the engine's eigenvalue solver): matrices Q T Q^T of known spectrum (Q
// orthogonal, T block diagonal with real eigenvalues and 2 x 2 blocks [[a, b], [-b, a]] of
// a +- i b), sizes 1 to 150, and a collocation matrix against Eigen's EigenSolver.
TEST(MultiDelayDde, EigenvaluesOnlyKnownSpectra) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {1, 2, 3, 5, 8, 13, 40, 97, 150}) {
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
    std::vector<cd> want;
    int i = 0;
    while (i < n) {
      const double a = 3.0 * u(gen), b = 0.1 + 2.0 * std::abs(u(gen));
      if (i + 1 < n && i % 3 != 2) {
        T(i, i) = T(i + 1, i + 1) = a;
        T(i, i + 1) = b;
        T(i + 1, i) = -b;
        want.push_back(cd(a, b));
        want.push_back(cd(a, -b));
        i += 2;
      } else {
        T(i, i) = a;
        want.push_back(cd(a, 0.0));
        ++i;
      }
    }
    const Eigen::MatrixXd R = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return u(gen); });
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(R).householderQ();
    Eigen::VectorXcd got;
    ASSERT_TRUE(eigenvaluesOnly(Q * T * Q.transpose(), got)) << n;
    expectSameSet(std::vector<cd>(got.data(), got.data() + got.size()), want, 1e-11,
                  "n=" + std::to_string(n));
  }
  const Multi m = threeDelays(3);
  const std::vector<DelayBlock> blocks = factorDelays(m.sys);
  const Eigen::MatrixXd M = lowRankCollocationMatrix(m.sys.A0, blocks, {12, 16, 20});
  Eigen::VectorXcd got, ref;
  ASSERT_TRUE(eigenvaluesOnly(M, got));
  ASSERT_TRUE(eigenvalues(M, ref));
  std::vector<cd> g(got.data(), got.data() + got.size()), r(ref.data(), ref.data() + ref.size());
  std::sort(g.begin(), g.end(), byRe);
  std::sort(r.begin(), r.end(), byRe);
  // The rightmost 20 (well conditioned; far collocation eigenvalues are not).
  expectSameSet(std::vector<cd>(g.begin(), g.begin() + 20),
                std::vector<cd>(r.begin(), r.begin() + 20), 1e-9, "collocation");
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(3, 3);
  bad(1, 2) = std::nan("");
  EXPECT_FALSE(eigenvaluesOnly(bad, got));
}
