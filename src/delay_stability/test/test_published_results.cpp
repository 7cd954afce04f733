// Published results of another delay-stability tool reproduced by the multi-delay engine
// (multi_delay_dde.h) to the digits published.
//
// Source: DDE-BIFTOOL (K. Engelborghs, T. Luzyanina, G. Samaey, D. Roose, J. Sieber, B. Haegeman,
// A. Verdonck et al.), demo 1 "Neuron", part "Hopf bifurcation" (demos/neuron/demo1_hopf.m and its
// published output demos/neuron/html/demo1_hopf.html, MATLAB R2018b, in the DDE-BIFTOOL
// repository github.com/DDE-BifTool/DDE-Biftool and on ddebiftool.sourceforge.net). The system
// is the two coupled neurons of Shayer and Campbell (SIAM J. Appl. Math. 61, 2000):
//
//   x1' = -kappa x1 + beta tanh(x1(t - taus)) + a12 tanh(x2(t - tau2))
//   x2' = -kappa x2 + beta tanh(x2(t - taus)) + a21 tanh(x1(t - tau1))
//
// with kappa = 0.5, beta = -1, a12 = 1, tau1 = tau2 = 0.2; linearised at x = 0 (tanh'(0) = 1):
// A0 = -kappa I, A_taus = beta I, A_tau1 = a21 e2 e1^T, A_tau2 = a12 e1 e2^T.
// Published (the printed Hopf points, 5 significant digits):
//   1. the first Hopf point in a21 at taus = 1.5: a21 = 0.80712, omega = 0.78197;
//   2. the second Hopf point (near the double Hopf point) in taus at a21 = 0.207:
//      taus = 8.6341, omega = 0.91575.
// Each is found here as the parameter where the real part of the engine's rightmost pair near
// i omega crosses zero (bisection), and checked against the published digits (half a unit of
// the last digit) and against a second method: Newton on the closed form of the characteristic
// equation, D(lambda) = (lambda + kappa - beta e^{-lambda taus})^2 - a12 a21 e^{-lambda (tau1 +
// tau2)} = 0 at lambda = i omega, i.e. i omega + kappa - beta e^{-i omega taus}
// = +-sqrt(a12 a21) e^{-i omega (tau1 + tau2) / 2}.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "delay_stability/multi_delay_dde.h"

using namespace delay_stability;
using cd = std::complex<double>;

namespace {

constexpr double kKappa = 0.5, kBeta = -1.0, kA12 = 1.0, kTau12 = 0.2;

MultiDelayDde neuron(double a21, double taus) {
  MultiDelayDde s;
  s.A0 = -kKappa * Eigen::Matrix2d::Identity();
  DelayTerm ts, t1, t2;
  ts.tau = taus;
  ts.A = kBeta * Eigen::Matrix2d::Identity();
  t1.tau = kTau12;
  t1.A = Eigen::Matrix2d::Zero();
  t1.A(1, 0) = a21;
  t2.tau = kTau12;
  t2.A = Eigen::Matrix2d::Zero();
  t2.A(0, 1) = kA12;
  s.terms = {ts, t1, t2};
  return s;
}

// The engine's root nearest i omega (among the rightmost 10).
cd rootNear(const MultiDelayDde& s, double omega) {
  MultiDelayOptions o;
  o.count = 10;
  const MultiDelayResult r = rightmostRoots(s, o);
  EXPECT_TRUE(r.converged);
  cd best(std::numeric_limits<double>::quiet_NaN(), 0.0);
  for (const cd& z : r.roots)
    if (!(std::abs(z - cd(0.0, omega)) >= std::abs(best - cd(0.0, omega)))) best = z;
  return best;
}

// The parameter in [lo, hi] where Re of the root near i omega crosses zero (bisection).
double crossing(const std::function<MultiDelayDde(double)>& sys, double lo, double hi,
                double omega) {
  double flo = rootNear(sys(lo), omega).real();
  const double fhi = rootNear(sys(hi), omega).real();
  EXPECT_LT(flo * fhi, 0.0) << "no crossing in [" << lo << ", " << hi << "]";
  for (int i = 0; i < 45 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f = rootNear(sys(mid), omega).real();
    if ((f < 0.0) == (flo < 0.0)) {
      lo = mid;
      flo = f;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Newton on F(omega, p) = i omega + kappa - beta e^{-i omega taus} - sign s e^{-i omega 0.2}
// (closed form at lambda = i omega) in (omega, p): p = s = sqrt(a12 a21) (unknownTaus false, taus
// given) or p = taus (unknownTaus true, s given). Returns false when it does not converge.
bool closedFormHopf(bool unknownTaus, double sign, double& omega, double& p, double fixed) {
  for (int it = 0; it < 50; ++it) {
    const double taus = unknownTaus ? p : fixed, s = unknownTaus ? fixed : p;
    const cd i(0.0, 1.0);
    const cd es = std::exp(-i * omega * taus), e2 = std::exp(-i * omega * kTau12);
    const cd F = i * omega + kKappa - kBeta * es - sign * s * e2;
    const cd dFdw = i + kBeta * i * taus * es + sign * s * i * kTau12 * e2;
    const cd dFdp = unknownTaus ? kBeta * i * omega * es : -sign * e2;
    Eigen::Matrix2d J;
    J << dFdw.real(), dFdp.real(), dFdw.imag(), dFdp.imag();
    const Eigen::Vector2d d = J.partialPivLu().solve(Eigen::Vector2d(F.real(), F.imag()));
    omega -= d[0];
    p -= d[1];
    if (d.norm() < 1e-15 * (1.0 + std::abs(omega) + std::abs(p))) return true;
  }
  return false;
}

std::string digits(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

}  // namespace

// 1. The first Hopf point: a21 = 0.80712, omega = 0.78197 at taus = 1.5 (DDE-BIFTOOL demo1_hopf,
// "Locating the first Hopf point").
TEST(PublishedResults, DdeBiftoolNeuronFirstHopfPoint) {
  const double a21 = crossing([](double a) { return neuron(a, 1.5); }, 0.7, 0.9, 0.78197);
  const cd lam = rootNear(neuron(a21, 1.5), 0.78197);
  EXPECT_NEAR(a21, 0.80712, 0.5e-5);
  EXPECT_NEAR(lam.imag(), 0.78197, 0.5e-5);
  EXPECT_NEAR(lam.real(), 0.0, 1e-9);
  // The closed form (one of the two factors of D has the pair).
  bool found = false;
  for (double sign : {1.0, -1.0}) {
    double w = 0.78, s = std::sqrt(0.8);
    if (!closedFormHopf(false, sign, w, s, 1.5) || std::abs(w - 0.78) > 0.05) continue;
    found = true;
    EXPECT_NEAR(s * s / kA12, a21, 1e-9);
    EXPECT_NEAR(w, lam.imag(), 1e-9);
  }
  EXPECT_TRUE(found);
  RecordProperty("a21", digits(a21));
  RecordProperty("omega", digits(lam.imag()));
}

// 2. The second Hopf point: taus = 8.6341, omega = 0.91575 at a21 = 0.207 (DDE-BIFTOOL
// demo1_hopf, "Switch to second Hopf bifurcation at double Hopf bifurcation", corrected with
// taus free).
TEST(PublishedResults, DdeBiftoolNeuronSecondHopfPoint) {
  const double a21 = 0.207;
  const double taus = crossing([a21](double t) { return neuron(a21, t); }, 8.4, 8.9, 0.91575);
  const cd lam = rootNear(neuron(a21, taus), 0.91575);
  EXPECT_NEAR(taus, 8.6341, 0.5e-4);
  EXPECT_NEAR(lam.imag(), 0.91575, 0.5e-5);
  EXPECT_NEAR(lam.real(), 0.0, 1e-9);
  bool found = false;
  for (double sign : {1.0, -1.0}) {
    double w = 0.915, t = 8.63;
    if (!closedFormHopf(true, sign, w, t, std::sqrt(kA12 * a21)) || std::abs(w - 0.915) > 0.05)
      continue;
    found = true;
    EXPECT_NEAR(t, taus, 1e-8);
    EXPECT_NEAR(w, lam.imag(), 1e-9);
  }
  EXPECT_TRUE(found);
  RecordProperty("taus", digits(taus));
  RecordProperty("omega", digits(lam.imag()));
}
