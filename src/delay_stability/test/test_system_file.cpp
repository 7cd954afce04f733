// The YAML system file (system_file.h): matrices of linear files, expression delays, the mass
// matrix, factors, the exact linearisation of nonlinear files against Jacobians worked out by
// hand, Newton's equilibrium against a closed form, the fast (muparser) evaluation against the
// symbolic one (GiNaC), the example files (Lambert W roots, the benchmark's numbers) and every
// bad input with its key and line.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>

#include "delay_stability/dde_checks.h"
#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/system_file.h"

namespace ds = delay_stability;
using cd = std::complex<double>;
using ds::SystemFile;
using ds::SystemFileError;
using ds::SystemPoint;

namespace {

const std::string kSystems = SYSTEMS_DIR;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// The message of the SystemFileError that f throws ("" when it does not throw).
template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const SystemFileError& e) {
    return e.what();
  }
  return "";
}

std::string parseError(const std::string& yaml) {
  return errorOf([&] { SystemFile::parse(yaml, "bad.yaml"); });
}

// Every piece must be in the message.
void expectMentions(const std::string& msg, const std::vector<std::string>& pieces) {
  ASSERT_FALSE(msg.empty()) << "no error";
  for (const auto& p : pieces) EXPECT_NE(msg.find(p), std::string::npos) << p << " | " << msg;
}

// The linear two-neuron example (line numbers matter for the error tests).
const char* kLinear =
    "states: [x1, x2]\n"                                          // 1
    "parameters: {kappa: 0.5, beta: -1.0, a12: 1.0, a21: 0.8}\n"  // 2
    "delays: {tau1: 0.2, tau2: 0.2, taus: 1.5}\n"                 // 3
    "A0: [[\"-kappa\", 0], [0, \"-kappa\"]]\n"                    // 4
    "A:\n"                                                        // 5
    "  taus: [[\"beta\", 0], [0, \"beta\"]]\n"                    // 6
    "  tau1: [[0, 0], [\"a21\", 0]]\n"                            // 7
    "  tau2: [[0, \"a12\"], [0, 0]]\n";                           // 8

Eigen::Matrix2d m2(double a, double b, double c, double d) {
  Eigen::Matrix2d m;
  m << a, b, c, d;
  return m;
}

const ds::DelayTerm& termOf(const SystemPoint& p, const std::string& delay) {
  for (std::size_t i = 0; i < p.term_delay.size(); ++i)
    if (p.term_delay[i] == delay) return p.dde.terms[i];
  ADD_FAILURE() << "no term of delay " << delay;
  return p.dde.terms.at(0);
}

// The effective A of a term (A, or B C).
Eigen::MatrixXd fullA(const ds::DelayTerm& t) {
  return t.A.size() ? t.A : Eigen::MatrixXd(t.B * t.C);
}

}  // namespace

TEST(SystemFile, LinearFileGivesItsMatrices) {
  const SystemFile f = SystemFile::parse(kLinear);
  EXPECT_FALSE(f.nonlinear());
  EXPECT_EQ(f.states(), (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(f.parameters(), (std::vector<std::string>{"kappa", "beta", "a12", "a21"}));
  EXPECT_EQ(f.delays(), (std::vector<std::string>{"tau1", "tau2", "taus"}));
  const SystemPoint p = f.at();
  EXPECT_EQ(p.equilibrium.size(), 0);
  EXPECT_EQ(Eigen::MatrixXd(p.dde.A0), Eigen::MatrixXd(m2(-0.5, 0, 0, -0.5)));
  ASSERT_EQ(p.dde.terms.size(), 3u);
  EXPECT_EQ(p.term_delay, (std::vector<std::string>{"taus", "tau1", "tau2"}));  // A's order
  EXPECT_EQ(termOf(p, "taus").A, Eigen::MatrixXd(m2(-1, 0, 0, -1)));
  EXPECT_EQ(termOf(p, "tau1").A, Eigen::MatrixXd(m2(0, 0, 0.8, 0)));
  EXPECT_EQ(termOf(p, "tau2").A, Eigen::MatrixXd(m2(0, 1, 0, 0)));
  EXPECT_EQ(termOf(p, "taus").tau, 1.5);
  EXPECT_EQ(p.values.at("a21"), 0.8);
  EXPECT_EQ(p.values.at("tau1"), 0.2);
  // Overrides of a parameter and a delay.
  const SystemPoint q = f.at({{"kappa", 2.0}, {"taus", 3.0}});
  EXPECT_EQ(q.dde.A0(1, 1), -2.0);
  EXPECT_EQ(termOf(q, "taus").tau, 3.0);
  EXPECT_EQ(f.defaults().at("kappa"), 0.5);  // overrides do not stick
}

TEST(SystemFile, ExpressionsAndExpressionDelays) {
  const SystemFile f = SystemFile::parse(
      "states: [x]\n"
      "parameters: {h: 0.3, g: 2.0}\n"
      "delays: {tau1: \"2*h\", tau2: \"tau1 + 0.5\", tau3: 0.25}\n"
      "A0: [[\"-g^2/4 + sqrt(g)*exp(-h)\"]]\n"
      "A: {tau1: [[\"tanh(h)*cos(g)\"]], tau2: [[\"-1/(1+g)\"]], tau3: [[\"log(g) - "
      "atan(h)\"]]}\n");
  SystemPoint p = f.at();
  EXPECT_NEAR(p.values.at("tau1"), 0.6, 1e-16);
  EXPECT_NEAR(p.values.at("tau2"), 1.1, 1e-15);
  const double h = 0.3, g = 2.0;
  EXPECT_NEAR(p.dde.A0(0, 0), -g * g / 4 + std::sqrt(g) * std::exp(-h), 1e-15);
  EXPECT_NEAR(termOf(p, "tau1").A(0, 0), std::tanh(h) * std::cos(g), 1e-15);
  EXPECT_NEAR(termOf(p, "tau2").A(0, 0), -1 / (1 + g), 1e-15);
  EXPECT_NEAR(termOf(p, "tau3").A(0, 0), std::log(g) - std::atan(h), 1e-15);
  // A delay follows its parameter; a delay given directly replaces its expression, and the
  // delays after it follow.
  p = f.at({{"h", 0.1}});
  EXPECT_NEAR(p.values.at("tau1"), 0.2, 1e-16);
  EXPECT_NEAR(termOf(p, "tau2").tau, 0.7, 1e-15);
  p = f.at({{"tau1", 2.0}});
  EXPECT_EQ(p.values.at("tau1"), 2.0);
  EXPECT_NEAR(p.values.at("tau2"), 2.5, 1e-15);
}

TEST(SystemFile, MassMatrixIsInverted) {
  const SystemFile f = SystemFile::parse(
      "states: [x1, x2]\n"
      "parameters: {m: 4.0, k: 3.0}\n"
      "delays: {tau: 0.5}\n"
      "M: [[2, 0], [1, \"m\"]]\n"
      "A0: [[\"-k\", 1], [0, -1]]\n"
      "A: {tau: {B: [[1], [2]], C: [[0.5, \"k\"]]}}\n");
  const SystemPoint p = f.at();
  // M^{-1} = [[1/2, 0], [-1/(2 m), 1/m]] by hand (m = 4).
  const Eigen::Matrix2d Minv = m2(0.5, 0, -1.0 / 8.0, 0.25);
  EXPECT_LE((p.dde.A0 - Minv * m2(-3, 1, 0, -1)).norm(), 1e-15);
  const ds::DelayTerm& t = termOf(p, "tau");
  ASSERT_EQ(t.B.rows(), 2);
  ASSERT_EQ(t.B.cols(), 1);
  Eigen::Vector2d b(1, 2);
  EXPECT_LE((t.B - Minv * b).norm(), 1e-15);
  EXPECT_EQ(t.C(0, 1), 3.0);
}

namespace {

// x1' = -x1 + tanh(x2(t - tau1)) + c1,  x2' = -2 x2 + x1^2 / 4 + sin(x1(t - tau2) - 2):
// with c1 = 2 - tanh(1/2) the equilibrium is (2, 1/2) (x2 = x1^2 / 8, x1 = tanh(x2) + c1).
std::string nonlinearYaml(const std::string& eq) {
  return "states: [x1, x2]\n"
         "parameters: {c1: " +
         num(2.0 - std::tanh(0.5)) +
         "}\n"
         "delays: {tau1: 0.4, tau2: 1.2}\n"
         "rhs:\n"
         "  x1: \"-x1 + tanh(x2(t-tau1)) + c1\"\n"
         "  x2: \"-2*x2 + x1^2/4 + sin(x1(t - tau2) - 2)\"\n" +
         eq + "\n";
}

}  // namespace

TEST(SystemFile, NonlinearLinearisationIsExact) {
  const SystemFile f = SystemFile::parse(nonlinearYaml("equilibrium: [2, 0.5]"));
  EXPECT_TRUE(f.nonlinear());
  const SystemPoint p = f.at();
  ASSERT_EQ(p.equilibrium.size(), 2);
  EXPECT_EQ(p.equilibrium(0), 2.0);
  EXPECT_LE(p.equilibrium_residual, 1e-15);
  // By hand: d/dx1(t) = [-1; x1/2 = 1], d/dx2(t) = [0; -2];
  // d/dx2(t - tau1) of tanh = 1 - tanh(1/2)^2; d/dx1(t - tau2) of sin(. - 2) = cos(0) = 1.
  EXPECT_LE((p.dde.A0 - m2(-1, 0, 1, -2)).norm(), 1e-15);
  const double T = std::tanh(0.5);
  EXPECT_LE((termOf(p, "tau1").A - Eigen::MatrixXd(m2(0, 1 - T * T, 0, 0))).norm(), 1e-15);
  EXPECT_LE((termOf(p, "tau2").A - Eigen::MatrixXd(m2(0, 0, 1, 0))).norm(), 1e-15);
  EXPECT_EQ(termOf(p, "tau2").tau, 1.2);
  // With M = diag(2, 1) (M x' = f): the first rows halved.
  const SystemFile g =
      SystemFile::parse(nonlinearYaml("equilibrium: [2, 0.5]\nM: [[2, 0], [0, 1]]"));
  const SystemPoint q = g.at();
  EXPECT_LE((q.dde.A0 - m2(-0.5, 0, 1, -2)).norm(), 1e-15);
  EXPECT_LE((termOf(q, "tau1").A - Eigen::MatrixXd(m2(0, (1 - T * T) / 2, 0, 0))).norm(), 1e-15);
  EXPECT_EQ(q.equilibrium, p.equilibrium);  // f = 0 does not depend on M
}

TEST(SystemFile, NewtonFindsTheClosedFormEquilibrium) {
  const SystemFile f = SystemFile::parse(nonlinearYaml("equilibrium_guess: [1.5, 0.2]"));
  const SystemPoint p = f.at();
  EXPECT_NEAR(p.equilibrium(0), 2.0, 1e-14);
  EXPECT_NEAR(p.equilibrium(1), 0.5, 1e-14);
  EXPECT_LE(f.rhs(p.equilibrium).lpNorm<Eigen::Infinity>(), 1e-14);
  // At another c1, Newton's equilibrium solves x2 = (x1^2 / 4 + sin(x1 - 2)) / 2,
  // x1 = tanh(x2) + c1.
  const SystemPoint q = f.at({{"c1", 1.0}});
  const double x1 = q.equilibrium(0), x2 = q.equilibrium(1);
  EXPECT_NEAR(x2, (x1 * x1 / 4 + std::sin(x1 - 2)) / 2, 1e-13);
  EXPECT_NEAR(x1, std::tanh(x2) + 1.0, 1e-13);
}

TEST(SystemFile, FastEvaluationAgreesWithSymbolic) {
  const SystemFile nl = SystemFile::parse(nonlinearYaml("equilibrium_guess: [1.5, 0.2]"));
  const SystemFile lin = SystemFile::load(kSystems + "/neural_network.yaml");
  const SystemFile ex = SystemFile::parse(
      "states: [x, y]\n"
      "parameters: {p: 0.7, q: -1.3}\n"
      "delays: {tau: \"1 + p^2\"}\n"
      "M: [[1, \"p\"], [0, \"2 + q^2\"]]\n"
      "A0: [[\"p*q - exp(q)\", \"abs(q)^1.5\"], [\"sinh(p)/cosh(q)\", \"-sqrt(1+p^2)\"]]\n"
      "A: {tau: [[\"atan(p/q)\", 0], [\"q^3\", \"log(1+p)\"]]}\n");
  for (const SystemFile* f : {&nl, &lin, &ex})
    for (double s : {0.9, 1.0, 1.3}) {
      ds::ValueMap o;
      for (const auto& name : f->parameters()) o[name] = s * f->defaults().at(name);
      const SystemPoint a = f->at(o), b = f->atSymbolic(o);
      EXPECT_LE((a.dde.A0 - b.dde.A0).norm(), 1e-14 * (1 + b.dde.A0.norm())) << f->source();
      ASSERT_EQ(a.dde.terms.size(), b.dde.terms.size());
      for (std::size_t k = 0; k < a.dde.terms.size(); ++k) {
        EXPECT_LE((fullA(a.dde.terms[k]) - fullA(b.dde.terms[k])).norm(),
                  1e-14 * (1 + fullA(b.dde.terms[k]).norm()));
        EXPECT_EQ(a.dde.terms[k].tau, b.dde.terms[k].tau);
      }
    }
}

TEST(SystemFile, DirectionalDerivativesOfHigherOrder) {
  const SystemFile f = SystemFile::parse(nonlinearYaml("equilibrium: [2, 0.5]"));
  const Eigen::Vector2d x(2.0, 0.5);
  // z = (x1, x2, x1(t-tau1), x2(t-tau1), x1(t-tau2), x2(t-tau2)).
  Eigen::VectorXd v(6), w(6), u(6);
  v << 0.3, -0.2, 0.5, 0.7, -0.4, 0.1;
  w << -0.6, 0.4, 0.2, -0.3, 0.8, 0.5;
  u << 0.1, 0.9, -0.5, 0.4, 0.6, -0.2;
  const double T = std::tanh(0.5), d1 = 1 - T * T, d2 = -2 * T * d1, d3 = d1 * (6 * T * T - 2);
  // First order: the Jacobians applied to v.
  Eigen::VectorXd g1 = f.directionalDerivative(x, {v});
  EXPECT_NEAR(g1(0), -v(0) + d1 * v(3), 1e-15);
  EXPECT_NEAR(g1(1), v(0) * 2 / 2 - 2 * v(1) + v(4), 1e-15);
  // Second: tanh'' v3 w3; (x1^2/4)'' = 1/2 v0 w0; sin'' = -sin(0) = 0.
  Eigen::VectorXd g2 = f.directionalDerivative(x, {v, w});
  EXPECT_NEAR(g2(0), d2 * v(3) * w(3), 1e-15);
  EXPECT_NEAR(g2(1), 0.5 * v(0) * w(0), 1e-15);
  // Third: tanh''' v3 w3 u3; sin''' = -cos(0) = -1.
  Eigen::VectorXd g3 = f.directionalDerivative(x, {v, w, u});
  EXPECT_NEAR(g3(0), d3 * v(3) * w(3) * u(3), 1e-15);
  EXPECT_NEAR(g3(1), -v(4) * w(4) * u(4), 1e-15);
}

TEST(SystemFile, NeuralNetworkFileLinearisesToTheLinearForm) {
  // DDE-BIFTOOL demo1 at its equilibrium 0: d tanh(0) = 1, so the linear form of the issue.
  const SystemFile nl = SystemFile::load(kSystems + "/neural_network.yaml");
  const SystemFile lin = SystemFile::parse(kLinear);
  const ds::ValueMap o = {{"a21", 0.8}};
  const SystemPoint a = nl.at(o), b = lin.at(o);
  EXPECT_EQ(a.equilibrium, Eigen::Vector2d::Zero());
  EXPECT_EQ(a.dde.A0, b.dde.A0);
  for (const char* d : {"tau1", "tau2", "taus"}) {
    const std::string dn = std::string(d) == "taus" ? "tau_s" : d;
    EXPECT_EQ(termOf(a, dn).A, termOf(b, d).A) << d;
    EXPECT_EQ(termOf(a, dn).tau, termOf(b, d).tau) << d;
  }
  const ds::MultiDelayResult ra = ds::rightmostRoots(a.dde), rb = ds::rightmostRoots(b.dde);
  ASSERT_TRUE(ra.converged && rb.converged);
  EXPECT_NEAR(ra.max_re, rb.max_re, 1e-12);
}

namespace {

// Closed-form roots a + W_k(b tau e^{-a tau}) / tau, sorted by real part.
std::vector<cd> lambertRoots(double a, double b, double tau) {
  const cd z = b * tau * std::exp(-a * tau);
  std::vector<cd> all;
  for (int k = -12; k <= 12; ++k) all.push_back(a + ds::checks::lambertW(z, k) / tau);
  std::sort(all.begin(), all.end(), [](cd p, cd q) { return p.real() > q.real(); });
  return all;
}

// Each of the first m expected roots has an engine root within 1e-10 (1 + |lambda|).
void expectRoots(const std::vector<cd>& got, const std::vector<cd>& want, std::size_t m,
                 const std::string& what) {
  ASSERT_GE(want.size(), m) << what;
  const std::vector<cd> first(want.begin(), want.begin() + m);
  EXPECT_LE(ds::checks::rootSetMismatch(first, got), 1e-10) << what;
}

}  // namespace

TEST(SystemFile, ScalarFileRootsAreLambertW) {
  const SystemFile f = SystemFile::load(kSystems + "/scalar.yaml");
  const double pts[][3] = {{-0.5, -1.0, 1.0}, {0.3, -2.0, 0.5}, {-1.0, 0.5, 2.0},
                           {0.0, -1.5, 1.0},  {-2.0, 3.0, 0.2}, {-0.2, -0.7, 20.0}};
  for (const auto& q : pts) {
    const std::string what = "a=" + num(q[0]) + " b=" + num(q[1]) + " tau=" + num(q[2]);
    ds::MultiDelayOptions o;
    o.count = 6;
    const ds::MultiDelayResult r =
        ds::rightmostRoots(f.at({{"a", q[0]}, {"b", q[1]}, {"tau", q[2]}}).dde, o);
    ASSERT_TRUE(r.converged) << what;
    const std::vector<cd> want = lambertRoots(q[0], q[1], q[2]);
    // The 6th may tie in real part with the 7th (a conjugate pair at the cut): compare 5.
    expectRoots(r.roots, want, 5, what);
  }
}

TEST(SystemFile, CoupledPairRootsAreBothLambertWFamilies) {
  // D factors into x' = -c x +- beta x(t - tau): the union of the two Lambert W families.
  const SystemFile f = SystemFile::load(kSystems + "/coupled_pair.yaml");
  const double pts[][3] = {{1.0, 0.8, 2.0}, {0.5, 1.5, 1.0}, {2.0, -0.7, 5.0}, {0.2, 0.1, 20.0}};
  for (const auto& q : pts) {
    const std::string what = "c=" + num(q[0]) + " beta=" + num(q[1]) + " tau=" + num(q[2]);
    std::vector<cd> all = lambertRoots(-q[0], q[1], q[2]), minus = lambertRoots(-q[0], -q[1], q[2]);
    all.insert(all.end(), minus.begin(), minus.end());
    std::sort(all.begin(), all.end(), [](cd p, cd r) { return p.real() > r.real(); });
    ds::MultiDelayOptions o;
    o.count = 8;
    const ds::MultiDelayResult r =
        ds::rightmostRoots(f.at({{"c", q[0]}, {"beta", q[1]}, {"tau", q[2]}}).dde, o);
    ASSERT_TRUE(r.converged) << what;
    expectRoots(r.roots, all, 7, what);
    EXPECT_NEAR(r.max_re, all[0].real(), 1e-10 * (1 + std::abs(all[0]))) << what;
  }
  // |beta| > c: the factor lambda + c + |beta| e^{-lambda tau} has the pair +-i w,
  // w = sqrt(beta^2 - c^2), at tau = acos(-c / |beta|) / w (c + |beta| cos(w tau) = 0,
  // w = |beta| sin(w tau)); the other factor's real root -c + W_0(|beta| tau e^{c tau}) / tau > 0.
  const double c = 0.6, beta = 0.9, w = std::sqrt(beta * beta - c * c);
  const double tau = std::acos(-c / beta) / w;
  ds::MultiDelayOptions o;
  o.count = 8;
  const ds::MultiDelayResult r =
      ds::rightmostRoots(f.at({{"c", c}, {"beta", beta}, {"tau", tau}}).dde, o);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(ds::checks::rootSetMismatch({cd(0, w), cd(0, -w)}, r.roots), 1e-10);
  EXPECT_EQ(r.unstable, 1);
  EXPECT_NEAR(r.max_re, (-c + ds::checks::lambertW(beta * tau * std::exp(c * tau), 0) / tau).real(),
              1e-10);
}

TEST(SystemFile, WrightFileCrossesAtHalfPi) {
  const SystemFile f = SystemFile::load(kSystems + "/wright.yaml");
  const ds::MultiDelayResult r0 = ds::rightmostRoots(f.at().dde);
  expectRoots(r0.roots, lambertRoots(0.0, -1.0, 1.0), 5, "b=1 tau=1");
  // b tau = pi / 2 through the parameter h (tau = h): the pair +-i b on the axis.
  const double b = 2.0, h = ds::checks::kPi / (2 * b);
  const ds::MultiDelayResult r = ds::rightmostRoots(f.at({{"b", b}, {"h", h}}).dde);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.max_re, 0.0, 1e-10);
  EXPECT_NEAR(std::abs(r.roots[0].imag()), b, 1e-10);
}

namespace {

// The benchmark system, written out independently of the file (bench_multi_delay_dde
// loads the file): the file must hold these numbers.
// function-length: table -- the benchmark's matrices, entry for entry
ds::MultiDelayDde bench10x3Numbers() {
  ds::MultiDelayDde s;
  s.A0 = Eigen::MatrixXd::Zero(10, 10);
  const double diag[] = {-0.6, -0.75, -0.9, -1.05, -1.2, -1.35, -1.5, -1.65, -1.8, -1.95};
  const double up[] = {0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45, 0.4};
  const double down[] = {-0.5, -0.54, -0.58, -0.62, -0.66, -0.7, -0.74, -0.78, -0.82};
  for (int i = 0; i < 10; ++i) s.A0(i, i) = diag[i];
  for (int i = 0; i < 9; ++i) {
    s.A0(i, i + 1) = up[i];
    s.A0(i + 1, i) = down[i];
  }
  s.A0(0, 9) = 0.3;
  s.A0(9, 0) = -0.2;
  const double Bt[3][2][10] = {{{0.42, 0.21, -0.48, -0.09, 0.5, -0.04, -0.49, 0.16, 0.45, -0.28},
                                {0.4, 0.25, -0.09, -0.36, -0.36, -0.08, 0.25, 0.4, 0.24, -0.1}},
                               {{0.45, -0.26, -0.39, 0.36, 0.29, -0.44, -0.18, 0.49, 0.05, -0.5},
                                {-0.17, -0.39, -0.32, 0.0, 0.31, 0.39, 0.18, -0.17, -0.39, -0.31}},
                               {{0.07, -0.5, 0.06, 0.48, -0.18, -0.44, 0.3, 0.36, -0.39, -0.26},
                                {-0.26, 0.07, 0.35, 0.37, 0.1, -0.24, -0.4, -0.26, 0.08, 0.36}}};
  const double C[3][2][10] = {{{0.6, 0.27, -0.35, -0.59, -0.18, 0.43, 0.57, 0.09, -0.49, -0.53},
                               {0.15, 0.42, 0.5, 0.34, 0.02, -0.31, -0.49, -0.44, -0.19, 0.16}},
                              {{0.53, -0.02, -0.54, -0.47, 0.11, 0.58, 0.41, -0.2, -0.6, -0.34},
                               {0.48, 0.45, 0.21, -0.13, -0.41, -0.5, -0.35, -0.04, 0.29, 0.48}},
                              {{0.32, -0.3, -0.6, -0.24, 0.38, 0.59, 0.15, -0.45, -0.56, -0.06},
                               {0.37, 0.07, -0.26, -0.48, -0.46, -0.23, 0.11, 0.4, 0.5, 0.37}}};
  const double tau[] = {0.1, 0.25, 0.5};
  for (int k = 0; k < 3; ++k) {
    ds::DelayTerm t;
    t.tau = tau[k];
    t.A = Eigen::MatrixXd::Zero(10, 10);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) t.A(i, j) = Bt[k][0][i] * C[k][0][j] + Bt[k][1][i] * C[k][1][j];
    s.terms.push_back(t);
  }
  return s;
}

}  // namespace

TEST(SystemFile, BenchFileHoldsTheBenchmarkNumbers) {
  const SystemFile f = SystemFile::load(kSystems + "/bench_10x3.yaml");
  const SystemPoint p = f.at();
  const ds::MultiDelayDde ref = bench10x3Numbers();
  EXPECT_EQ(p.dde.A0, ref.A0);
  ASSERT_EQ(p.dde.terms.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(p.dde.terms[k].tau, ref.terms[k].tau);
    EXPECT_EQ(p.dde.terms[k].B.cols(), 2);  // rank 2, given by the factors
    EXPECT_LE((fullA(p.dde.terms[k]) - ref.terms[k].A).cwiseAbs().maxCoeff(), 1e-15) << k;
  }
  const ds::MultiDelayResult r = ds::rightmostRoots(p.dde), q = ds::rightmostRoots(ref);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(r.max_re, 0.0);  // stable
  EXPECT_NEAR(r.max_re, q.max_re, 1e-12);

  // The cost of at() (printed, not asserted: the quick tier has no wall clock).
  const int reps = 2000;
  double sink = 0.0;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) sink += f.at().dde.A0(0, 0);
  auto t1 = std::chrono::steady_clock::now();
  std::printf("at() of bench_10x3.yaml (numbers): %.2f us\n",
              std::chrono::duration<double, std::micro>(t1 - t0).count() / reps);
  // The same system with every entry an expression of a parameter.
  std::ostringstream y;
  y << "states: [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10]\nparameters: {s: 1.0}\n"
    << "delays: {tau1: 0.1, tau2: 0.25, tau3: \"2*tau2\"}\nA0:\n";
  for (int i = 0; i < 10; ++i) {
    y << "  - [";
    for (int j = 0; j < 10; ++j) y << (j ? ", " : "") << "\"s*" << num(ref.A0(i, j)) << "\"";
    y << "]\n";
  }
  y << "A:\n";
  for (int k = 0; k < 3; ++k) {
    y << "  tau" << k + 1 << ":\n";
    for (int i = 0; i < 10; ++i) {
      y << "    - [";
      for (int j = 0; j < 10; ++j)
        y << (j ? ", " : "") << "\"s^2*" << num(ref.terms[k].A(i, j)) << "\"";
      y << "]\n";
    }
  }
  const SystemFile e = SystemFile::parse(y.str());
  const SystemPoint pe = e.at();
  EXPECT_LE((pe.dde.A0 - ref.A0).norm(), 1e-14);
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) sink += e.at({{"s", 1.0 + 1e-6 * i}}).dde.A0(0, 0);
  t1 = std::chrono::steady_clock::now();
  std::printf("at() of bench_10x3 with 400 expression entries: %.2f us (sink %g)\n",
              std::chrono::duration<double, std::micro>(t1 - t0).count() / reps, sink);
}

// at() from two threads at once (and parsing beside it) gives what one thread gives.
TEST(SystemFile, AtFromSeveralThreads) {
  const SystemFile f = SystemFile::parse(nonlinearYaml("equilibrium_guess: [1.5, 0.2]"));
  std::vector<double> c1(200), serial(200), parallel(200);
  for (int i = 0; i < 200; ++i) {
    c1[i] = 1.0 + 0.005 * i;
    serial[i] = f.at({{"c1", c1[i]}}).dde.terms[0].A(0, 1);
  }
  auto work = [&](int start) {
    for (int i = start; i < 200; i += 2) {
      parallel[i] = f.at({{"c1", c1[i]}}).dde.terms[0].A(0, 1);
      if (i % 50 == start) SystemFile::parse(kLinear);  // GiNaC in the other thread
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(parallel, serial);
}

// ---------------------------------------------------------------------------------------------
// Bad input: every message names the key and the line.

TEST(SystemFileErrors, UnknownNameListsTheKnownOnes) {
  std::string y = kLinear;
  y.replace(y.find("\"-kappa\", 0]"), 8, "\"-kapa\"");
  expectMentions(parseError(y),
                 {"bad.yaml:4:", "A0[0][0]", "unknown name kapa", "known names: kappa, beta"});
}

TEST(SystemFileErrors, WrongShape) {
  std::string y = kLinear;
  y.replace(y.find("  tau1: [[0, 0], "), 17, "  tau1: [[0, 0, 1], ");
  expectMentions(parseError(y), {"bad.yaml:7:", "A.tau1", "2 x 2", "row 0 has 3 entries"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\nA0: [[1], [2]]\n"),
                 {"bad.yaml:3:", "A0", "1 x 1", "2 rows"});
  expectMentions(parseError("states: [x, y]\ndelays: {tau: 1}\nA0: [[1, 0], [0, 1]]\n"
                            "A: {tau: {B: [[1], [2]], C: [[1, 2, 3]]}}\n"),
                 {"bad.yaml:4:", "A.tau.C", "1 x 2"});
}

TEST(SystemFileErrors, BadDelays) {
  std::string y = kLinear;
  y.replace(y.find("taus: 1.5"), 9, "taus: -1.5");
  expectMentions(parseError(y), {"bad.yaml:3:", "delays.taus", "> 0"});
  y = kLinear;
  y.replace(y.find("taus: 1.5"), 9, "taus: \"beta + 1\"");  // 0 at the defaults
  expectMentions(parseError(y), {"bad.yaml:3:", "delays.taus", "evaluates to 0"});
  const SystemFile f = SystemFile::parse(kLinear);
  expectMentions(errorOf([&] { f.at({{"tau1", 0.0}}); }), {"tau1", "> 0"});
  // A matrix for a name that is not a delay.
  y = kLinear;
  y.replace(y.find("  tau2: [[0, \"a12\"]"), 6, "  taux");
  expectMentions(parseError(y), {"bad.yaml:8:", "A.taux", "not a delay", "tau1, tau2, taus"});
}

TEST(SystemFileErrors, DelayedStateWithUnknownDelayOrState) {
  std::string y = nonlinearYaml("equilibrium: [2, 0.5]");
  y.replace(y.find("x2(t-tau1)"), 10, "x2(t-tau9)");
  expectMentions(parseError(y),
                 {"bad.yaml:5:", "rhs.x1", "unknown delay 'tau9'", "delays: tau1, tau2"});
  y = nonlinearYaml("equilibrium: [2, 0.5]");
  y.replace(y.find("x2(t-tau1)"), 10, "x3(t-tau1)");
  expectMentions(parseError(y), {"bad.yaml:5:", "rhs.x1", "'x3' is not a state"});
}

TEST(SystemFileErrors, NonFiniteValues) {
  expectMentions(parseError("states: [x]\nparameters: {a: .inf}\ndelays: {tau: 1}\nA0: [[a]]\n"),
                 {"bad.yaml:2:", "parameters.a", "finite number"});
  const SystemFile f =
      SystemFile::parse("states: [x]\nparameters: {a: 1}\ndelays: {tau: 1}\nA0: [[\"log(a)\"]]\n");
  expectMentions(errorOf([&] { f.at({{"a", -1.0}}); }), {":4:", "A0[0][0]", "not finite"});
  expectMentions(errorOf([&] { f.at({{"a", NAN}}); }), {"a = nan", "not a finite number"});
}

TEST(SystemFileErrors, EquilibriumThatDoesNotSolve) {
  const std::string y = nonlinearYaml("equilibrium: [2, 0.6]");
  // The residual named: f2 = -2 (0.6) + 2^2 / 4 + sin(0) = -0.2 by hand (|f1| = 0.075).
  expectMentions(errorOf([&] { SystemFile::parse(y, "bad.yaml").at(); }),
                 {"bad.yaml:7:", "equilibrium", "does not solve f = 0", "max |f(x)| = 0.2 "});
}

TEST(SystemFileErrors, DuplicateNames) {
  expectMentions(parseError("states: [x, a]\nparameters: {a: 1}\ndelays: {tau: 1}\nA0: [[1]]\n"),
                 {"bad.yaml:2:", "duplicate name 'a'", "states"});
  expectMentions(parseError("states: [x]\nparameters: {a: 1, a: 2}\ndelays: {tau: 1}\nA0: [[1]]\n"),
                 {"bad.yaml:2:", "duplicate name 'a'"});
  expectMentions(
      parseError("states: [x]\ndelays: {tau: 1}\nA0: [[1]]\nA: {tau: [[1]], tau: [[2]]}\n"),
      {"bad.yaml:4:", "duplicate name 'tau'"});
}

TEST(SystemFileErrors, MissingAndUnknownKeys) {
  expectMentions(parseError("delays: {tau: 1}\nA0: [[1]]\n"), {"missing key 'states'"});
  expectMentions(parseError("states: [x]\nA0: [[1]]\n"), {"missing key 'delays'"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\n"), {"missing key 'A0'", "rhs"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\nA0: [[1]]\nBogus: 1\n"),
                 {"bad.yaml:4:", "Bogus", "unknown key", "allowed: states"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\nrhs: {x: \"-x\"}\n"),
                 {"exactly one of 'equilibrium'"});
  expectMentions(
      parseError("states: [x, y]\ndelays: {tau: 1}\nrhs: {x: \"-x\"}\nequilibrium: [0, 0]\n"),
      {"bad.yaml:3:", "missing the right-hand side of state 'y'"});
  const SystemFile f = SystemFile::parse(kLinear);
  expectMentions(
      errorOf([&] {
        f.at({{"kapa", 1.0}});
      }),
      {"unknown parameter or delay 'kapa'", "kappa, beta, a12, a21", "tau1, tau2, taus"});
  expectMentions(errorOf([&] { SystemFile::load("/nonexistent/sys.yaml"); }),
                 {"/nonexistent/sys.yaml", "cannot read"});
}

TEST(SystemFileErrors, BadNamesSyntaxAndMass) {
  expectMentions(parseError("states: [t]\ndelays: {tau: 1}\nA0: [[1]]\n"),
                 {"bad.yaml:1:", "'t' is not a valid name"});
  expectMentions(parseError("states: [x__1]\ndelays: {tau: 1}\nA0: [[1]]\n"),
                 {"'x__1' is not a valid name"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\nA0: [[\"1 +\"]]\n"),
                 {"bad.yaml:3:", "A0[0][0]", "cannot parse '1 +'"});
  expectMentions(parseError("states: [x]\ndelays: {tau: 1}\nA0: [[\"foo(1)\"]]\n"),
                 {"bad.yaml:3:", "A0[0][0]", "foo"});
  const SystemFile f = SystemFile::parse(
      "states: [x]\nparameters: {m: 1}\ndelays: {tau: 1}\nM: [[\"m\"]]\nA0: [[1]]\n");
  expectMentions(errorOf([&] { f.at({{"m", 0.0}}); }), {":4:", "M", "singular"});
}
