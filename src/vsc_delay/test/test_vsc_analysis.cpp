// Spectral analyses of paper 003 that use the shared root engine (delay_stability/dde_roots.h):
// decay-rate optimum against eq. (41), Stepan's count against the spectral count, the fast chart
// against per-point engine solves, eq. (44), and the delayed simulation against the rightmost root.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "delay_stability/dde_checks.h"
#include "delay_stability/dde_roots.h"
#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/system_file.h"
#include "sim_core/param_file.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/d_subdivision.h"
#include "vsc_delay/decay_optimum.h"
#include "vsc_delay/delayed_simulation.h"
#include "vsc_delay/gain_chart.h"
#include "vsc_delay/linear_analysis.h"

using namespace vsc_delay;
using cd = std::complex<double>;

namespace {
VscParams load(const std::string& name) {
  return VscParams::fromParams(sim_core::loadParamFile(std::string(CONFIG_DIR) + "/" + name));
}
PlantMatrix nonlinearJacobian(const std::string& file, double delta, double u) {
  const BicycleModel model(load(file), TyreKind::kPac2002);
  PlantMatrix M;
  M.A = principalEquilibrium(EquilibriumFinder(model, delta, u).find()).J;
  return M;
}
}  // namespace

TEST(DecayOptimum, NumericalOptimumEqualsEquation41BelowTauStar) {
  const PlantMatrix M = linearMatrix(load("vsc_understeer.yaml"), 35.0);
  const auto ts = tauStar(M.b0(), M.c0());
  ASSERT_TRUE(ts.has_value());
  std::mt19937 rng(3);
  for (double f : {0.15, 0.4, 0.7, 0.9}) {
    const double tau = f * *ts;
    const double z41 = *zetaMaxTripleRoot(M.b0(), M.c0(), tau);
    const DecayOptimum opt = optimiseDecay(M, tau);
    EXPECT_EQ(opt.method, "triple real root") << tau;
    EXPECT_NEAR(opt.zeta, z41, 1e-6) << tau;
    ASSERT_TRUE(opt.formula41.has_value());
    EXPECT_NEAR(*opt.formula41, z41, 1e-12);
    // the engine agrees that the rightmost root sits at -zeta (a triple root: ~eps^(1/3))
    EXPECT_NEAR(opt.engine_max_re, -z41, 1e-4 * (1.0 + z41));
    // no gain point nearby does better than (41)
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 30; ++i) {
      const double s = std::pow(10.0, -1.0 - 3.0 * (i % 4) / 3.0);
      const double kv = opt.kv + s * n(rng) * (1.0 + std::abs(opt.kv));
      const double kr = opt.kr + s * n(rng) * (1.0 + std::abs(opt.kr));
      EXPECT_GE(rightmostRe(M, kv, kr, tau), -z41 - 1e-7) << kv << " " << kr;
    }
  }
}

TEST(DecayOptimum, DoublePairSolvesEquation44AboveTauStar) {
  const PlantMatrix M = nonlinearJacobian("vsc_understeer.yaml", 0.2, 15.0);
  const auto ts = tauStar(M.b0(), M.c0());
  ASSERT_TRUE(ts.has_value());
  for (double f : {1.2, 1.6}) {
    const double tau = f * *ts;
    const auto pairs = solveDoublePair(M, tau);
    ASSERT_FALSE(pairs.empty());
    for (const auto& p : pairs) {
      // a double root of (21): D = D' = 0 at -zeta + i omega
      cd d1;
      const cd d0 = characteristic21(M, p.kv, p.kr, tau, cd(-p.zeta, p.omega), &d1);
      const double sc = 1.0 + p.omega * p.omega + std::abs(M.c0());
      EXPECT_LT(std::abs(d0), 1e-9 * sc);
      EXPECT_LT(std::abs(d1), 1e-9 * sc);
      // and the printed (44)
      const Eigen::Vector2d r = eq44Residual(M.b0(), M.c0(), tau, p.zeta, p.omega);
      EXPECT_LT(r.norm(), 1e-8 * sc) << p.zeta << " " << p.omega;
    }
    const DecayOptimum opt = optimiseDecay(M, tau);
    EXPECT_FALSE(opt.formula41.has_value());
    EXPECT_GT(opt.zeta, 0.0);
    EXPECT_NEAR(opt.engine_max_re, -opt.zeta, 1e-5 * (1.0 + opt.zeta));
  }
}

TEST(Stepan, CountEqualsTheSpectralCountOnRandomGains) {
  std::mt19937 rng(5);
  const PlantMatrix Ms[] = {linearMatrix(load("vsc_understeer.yaml"), 35.0),
                            linearMatrix(load("vsc_oversteer.yaml"), 35.0),
                            nonlinearJacobian("vsc_understeer.yaml", 0.2, 15.0),
                            nonlinearJacobian("vsc_oversteer.yaml", 0.07, 15.0)};
  std::uniform_real_distribution<double> dkv(-3.0, 3.0), dkr(-20.0, 25.0), dtau(0.0, 0.8);
  int unstable_seen = 0, cases = 0;
  for (const PlantMatrix& M : Ms) {
    for (int i = 0; i < 60; ++i) {
      const double kv = dkv(rng), kr = dkr(rng), tau = dtau(rng);
      const int N = stepanCount(M, kv, kr, tau);
      if (N < 0) continue;  // on a boundary (measure zero)
      const int spectral = delay_stability::unstableRootCount(rankOne(M, kv, kr, tau));
      EXPECT_EQ(N, spectral) << kv << " " << kr << " " << tau;
      unstable_seen += N > 0;
      ++cases;
    }
  }
  EXPECT_GT(cases, 200);
  EXPECT_GT(unstable_seen, 20);
}

TEST(Chart, WarmStartedChartEqualsPerPointEngineSolves) {
  const PlantMatrix M = nonlinearJacobian("vsc_oversteer.yaml", 0.07, 15.0);
  const double tau = 0.2;
  const delay_stability::GridAxis kv{-1.0, 1.5, 25}, kr{-5.0, 12.0, 21};
  ChartStats st;
  const auto chart = computeChart(M, tau, kv, kr, 2, nullptr, &st);
  ASSERT_EQ(chart.size(), 25u * 21u);
  for (const auto& p : chart) {
    const auto res = delay_stability::rightmostRoots(rankOne(M, p.kv, p.kr, tau));
    EXPECT_NEAR(p.max_re, res.max_re, 1e-7 * (1.0 + std::abs(res.max_re))) << p.kv << " " << p.kr;
    EXPECT_EQ(p.unstable, delay_stability::unstableRootCount(rankOne(M, p.kv, p.kr, tau)));
  }
  EXPECT_LT(st.engine_calls, st.points / 2);  // the warm start does most of the work
}

TEST(Simulation, SmallPerturbationDecaysAtTheRightmostRoot) {
  // linear tyres and small steering: the delayed loop is the DDE (18) near its equilibrium
  const VscParams p = load("vsc_understeer.yaml");
  const BicycleModel model(p, TyreKind::kLinear);
  const double u = 20.0, delta = 0.002, tau = 0.15;
  const Equilibrium e = principalEquilibrium(EquilibriumFinder(model, delta, u).find());
  PlantMatrix M;
  M.A = e.J;
  for (const Eigen::Vector2d& k : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.2, 3.0)}) {
    const auto roots = delay_stability::rightmostRoots(rankOne(M, k[0], k[1], tau));
    LoopSetup s;
    s.delta = delta;
    s.u = u;
    s.kv = k[0];
    s.kr = k[1];
    s.tau = tau;
    s.v0 = e.v;
    s.r0 = e.r;
    SimOptions o;
    o.duration = 2.5;
    o.dt_max = 0.001;
    const Eigen::Vector2d x0(e.v, e.r + 1e-3);
    const Trajectory tr = simulateDelayedLoop(model, s, Eigen::Vector2d(e.v, e.r), x0, o);
    const double rate = fittedExponent(tr, Eigen::Vector2d(e.v, e.r), 0.5, 2.0);
    EXPECT_NEAR(rate, roots.max_re, 0.05 * std::abs(roots.max_re)) << k.transpose();
  }
}

// delay_stability's system file of paper 003's linear loop (systems/vsc_linear.yaml: eq. (13)
// and B = [[0, 0], [k_v, -k_r]] as expressions) gives the roots of rankOne(linearMatrix(...)),
// on the generic several-delay engine, to 1e-9; its defaults are the oversteer vehicle's.
TEST(VscSystemFile, FileGivesTheVehicleToolsRoots) {
  const delay_stability::SystemFile f =
      delay_stability::SystemFile::load(std::string(SYSTEMS_DIR) + "/vsc_linear.yaml");
  for (const char* file : {"vsc_oversteer.yaml", "vsc_understeer.yaml"}) {
    const VscParams p = load(file);
    if (std::string(file) == "vsc_oversteer.yaml") {
      const std::pair<const char*, double> table[] = {{"m", p.m}, {"I_z", p.I_z}, {"a", p.a},
                                                      {"b", p.b}, {"C_f", p.C_f}, {"C_r", p.C_r}};
      for (const auto& kv : table) EXPECT_EQ(f.defaults().at(kv.first), kv.second) << kv.first;
    }
    const double cases[][4] = {{25.0, 0.5, 3.0, 0.1},
                               {15.0, -0.2, 3.0, 0.2},
                               {35.0, 1.0, 6.0, 0.3},
                               {10.0, 0.3, 0.0, 0.5}};
    for (const auto& c : cases) {
      const std::string what = std::string(file) + " u=" + std::to_string(c[0]) +
                               " kv=" + std::to_string(c[1]) + " tau=" + std::to_string(c[3]);
      const auto ref =
          delay_stability::rightmostRoots(rankOne(linearMatrix(p, c[0]), c[1], c[2], c[3]));
      const delay_stability::MultiDelayResult r =
          delay_stability::rightmostRoots(f.at({{"m", p.m},
                                                {"I_z", p.I_z},
                                                {"a", p.a},
                                                {"b", p.b},
                                                {"C_f", p.C_f},
                                                {"C_r", p.C_r},
                                                {"u", c[0]},
                                                {"k_v", c[1]},
                                                {"k_r", c[2]},
                                                {"tau", c[3]}})
                                              .dde);
      ASSERT_TRUE(r.converged) << what;
      ASSERT_TRUE(ref.converged) << what;
      EXPECT_NEAR(r.max_re, ref.max_re, 1e-9 * (1 + std::abs(ref.max_re))) << what;
      EXPECT_EQ(r.unstable, ref.unstable) << what;
      EXPECT_LE(delay_stability::checks::rootSetMismatch(ref.roots, r.roots), 1e-9) << what;
    }
  }
}
