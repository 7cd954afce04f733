// Delay margins of the 2-state VSC loop (vsc_margin.h) and the delay-margin / margin-chart
// commands. Expectations: the closed form of the crossing frequencies of eq. (21)
// (|P(i w)| = |Q(i w)| is a quadratic in w^2), bisection on the spectral abscissa with the root
// engine, and paper 003's gain charts at fixed delays.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sim_core/json.h"
#include "sim_core/param_file.h"
#include "sim_testing/cli_run.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/gain_chart.h"
#include "vsc_delay/linear_analysis.h"
#include "vsc_delay/vsc_margin.h"
#include "vsc_delay/vsc_stability_cli.h"

using namespace vsc_delay;
using cd = std::complex<double>;

namespace {

const std::string kUs = std::string(CONFIG_DIR) + "/vsc_understeer.yaml";
const std::string kOs = std::string(CONFIG_DIR) + "/vsc_oversteer.yaml";

VscParams params(const std::string& f) { return VscParams::fromParams(sim_core::loadParamFile(f)); }

// The Jacobian (35) at the principal equilibrium for steering delta.
PlantMatrix jacobianAt(const std::string& f, double u, double delta) {
  const BicycleModel model(params(f), TyreKind::kPac2002);
  const auto eqs = EquilibriumFinder(model, delta, u).find();
  PlantMatrix M;
  M.A = principalEquilibrium(eqs).J;
  return M;
}

// Closed form: D = P - Q e^{-lambda tau}, P = lambda^2 - b0 lambda + c0, Q = q0 - lambda k_r.
// |P(i w)|^2 = |Q(i w)|^2:  w^4 + (b0^2 - 2 c0 - k_r^2) w^2 + c0^2 - q0^2 = 0, and at a crossing
// w tau = arg(Q / P) (mod 2 pi).
double closedFormMargin(const PlantMatrix& M, double kv, double kr, double& omega) {
  const double b0 = M.b0(), c0 = M.c0(), q0 = M.a11() * kr + M.a12() * kv;
  const double B = b0 * b0 - 2.0 * c0 - kr * kr, C = c0 * c0 - q0 * q0;
  const double disc = B * B - 4.0 * C;
  double best = std::numeric_limits<double>::infinity();
  omega = std::nan("");
  if (disc < 0.0) return best;
  for (double s : {-1.0, 1.0}) {
    const double w2 = 0.5 * (-B + s * std::sqrt(disc));
    if (!(w2 > 0.0)) continue;
    const double w = std::sqrt(w2);
    const cd l(0.0, w);
    const cd P = l * l - b0 * l + c0, Q = q0 - l * kr;
    double a = std::arg(Q / P);
    if (a < 0.0) a += 2.0 * M_PI;
    if (a / w < best) {
      best = a / w;
      omega = w;
    }
  }
  return best;
}

double bisection(const PlantMatrix& M, double kv, double kr, double tau_max, double step) {
  auto unstable = [&](double t) {
    delay_stability::RootOptions ro;
    ro.count = 2;
    return delay_stability::rightmostRoots(rankOne(M, kv, kr, t), ro).max_re >= 0.0;
  };
  if (unstable(0.0)) return 0.0;
  double lo = 0.0;
  for (double t = step; t <= tau_max; t += step) {
    if (unstable(t)) {
      double hi = t;
      for (int i = 0; i < 60 && hi - lo > 1e-11; ++i) {
        const double mid = 0.5 * (lo + hi);
        (unstable(mid) ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = t;
  }
  return std::numeric_limits<double>::infinity();
}

using sim_testing::CliRun;
CliRun run(std::vector<std::string> args) {
  return sim_testing::runCli(runVscStability, "vsc_stability", std::move(args));
}

}  // namespace

TEST(VscMargin, EqualsClosedFormAndBisection) {
  struct Case {
    PlantMatrix M;
    double kv, kr;
  };
  const std::vector<Case> cases = {
      {linearMatrix(params(kOs), 30.0), 5.0, 3.0}, {linearMatrix(params(kOs), 30.0), 2.0, 10.0},
      {linearMatrix(params(kOs), 35.0), 8.0, 0.0}, {linearMatrix(params(kUs), 20.0), -3.0, 5.0},
      {jacobianAt(kUs, 20.0, 0.02), 1.0, 8.0},     {jacobianAt(kOs, 25.0, 0.01), 6.0, 4.0},
  };
  int finite = 0;
  for (const Case& c : cases) {
    const delay_stability::DelayMarginResult r = vscDelayMargin(c.M, c.kv, c.kr);
    double w = 0.0;
    const double cf = closedFormMargin(c.M, c.kv, c.kr, w);
    const double bi = bisection(c.M, c.kv, c.kr, 3.0, 0.002);
    if (r.max_re_0 >= 0.0) {
      EXPECT_EQ(r.tau_margin, 0.0);
      EXPECT_EQ(bi, 0.0);
      continue;
    }
    if (std::isinf(bi)) {
      EXPECT_TRUE(r.tau_margin > 3.0) << r.tau_margin;
      continue;
    }
    ++finite;
    EXPECT_NEAR(r.tau_margin, bi, 1e-6) << c.kv << ", " << c.kr;
    EXPECT_NEAR(r.tau_margin, cf, 1e-9 * (1.0 + cf)) << c.kv << ", " << c.kr;
    EXPECT_NEAR(r.omega, w, 1e-8 * (1.0 + w));
  }
  EXPECT_GE(finite, 4);
}

// Stable for every delay where |G(i w)| < 1 at every frequency (no crossing in the closed form).
TEST(VscMargin, StableForEveryDelayWithoutCrossing) {
  const PlantMatrix M = jacobianAt(kUs, 20.0, 0.02);
  const delay_stability::DelayMarginResult r = vscDelayMargin(M, 1.0, 2.0);
  double w = 0.0;
  EXPECT_TRUE(std::isinf(closedFormMargin(M, 1.0, 2.0, w)));
  EXPECT_TRUE(std::isinf(r.tau_margin));
  EXPECT_TRUE(std::isinf(bisection(M, 1.0, 2.0, 3.0, 0.01)));
}

// Margin map and the delayed gain charts of paper 003 agree.
TEST(VscMargin, MapConsistentWithCharts) {
  const PlantMatrix M = linearMatrix(params(kOs), 30.0);
  const delay_stability::GridAxis kv{-10.0, 20.0, 21}, kr{-10.0, 30.0, 21};
  std::vector<double> xs, ys;
  for (int i = 0; i < kv.n; ++i) xs.push_back(kv.at(i));
  for (int j = 0; j < kr.n; ++j) ys.push_back(kr.at(j));
  const delay_stability::MarginMap map(vscAffineLoop(M));
  const auto mp = map.grid(xs, ys, 2);
  int compared = 0;
  for (double tau : {0.05, 0.1, 0.2}) {
    const auto ch = computeChart(M, tau, kv, kr, 2);
    for (const ChartPoint& p : ch) {
      const int i = static_cast<int>(std::lround((p.kv - kv.lo) / (kv.hi - kv.lo) * (kv.n - 1)));
      const int j = static_cast<int>(std::lround((p.kr - kr.lo) / (kr.hi - kr.lo) * (kr.n - 1)));
      const delay_stability::MarginPoint& m = mp[i * kr.n + j];
      ASSERT_NEAR(m.x, p.kv, 1e-12);
      ASSERT_NEAR(m.y, p.kr, 1e-12);
      if (std::abs(m.tau_margin - tau) < 1e-6) continue;
      const bool stable = p.max_re < 0.0;
      if (m.tau_margin > tau) {
        EXPECT_TRUE(stable) << p.kv << ", " << p.kr << " margin " << m.tau_margin;
      }
      if (m.tau_margin > 0.0 && m.tau_margin < tau && stable) {
        // stable again after the first crossing: allowed, but then not stable at the margin
        EXPECT_GE(delay_stability::rightmostRoots(rankOne(M, p.kv, p.kr, m.tau_margin)).max_re,
                  -1e-6);
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(VscMargin, Cli) {
  CliRun r = run(
      {"delay-margin", "--params", kOs, "--speed", "30", "--linear", "--gains", "5,3", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  double w = 0.0;
  const double cf = closedFormMargin(linearMatrix(params(kOs), 30.0), 5.0, 3.0, w);
  sim_core::json::Json j = sim_core::json::parse(r.out);
  ASSERT_TRUE(j["tau_margin"].is_number());
  EXPECT_NEAR(j["tau_margin"].get<double>(), cf, 1e-9);
  EXPECT_EQ(j["method"], "crossing");
  EXPECT_EQ(j["kv"].get<double>(), 5.0);
  EXPECT_EQ(j["model"], "linear");
  r = run({"delay-margin", "--params", kUs, "--speed", "20", "--steer", "0.02", "--gains", "1,2",
           "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  j = sim_core::json::parse(r.out);
  EXPECT_TRUE(j["tau_margin"].is_null());  // stable for every delay
  EXPECT_TRUE(j["omega"].is_null());
  EXPECT_EQ(j["model"], "pac2002");
  r = run({"delay-margin", "--params", kOs, "--speed", "30", "--linear", "--gains", "5"});
  EXPECT_EQ(r.rc, 2);
  r = run({"delay-margin", "--params", kOs, "--speed", "-3", "--linear", "--gains", "5,3"});
  EXPECT_EQ(r.rc, 2);

  const std::string out = "/tmp/vsc_margin_test_m.csv";
  r = run({"margin-chart", "--params", kOs, "--speed", "30", "--linear", "--kv", "-10:20:9", "--kr",
           "-10:30:9", "--levels", "0.1", "--out", out, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  j = sim_core::json::parse(r.out);
  ASSERT_EQ(j["levels"].size(), 1u);
  EXPECT_EQ(j["levels"][0]["tau"].get<double>(), 0.1);
  EXPECT_EQ(j["points"], 81);
  EXPECT_EQ(j["out"], out);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "kv,kr,tau_margin,omega,delay_helps");
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 81);
  r = run({"margin-chart", "--params", kOs, "--speed", "30", "--linear", "--kv", "20:-10:9", "--kr",
           "-10:30:9", "--out", out});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--kv"), std::string::npos);
  r = run({"margin-chart", "--params", kOs, "--speed", "30", "--linear", "--kv", "-10:20:9", "--kr",
           "-10:30:9", "--levels", "0,0.1", "--out", out});
  EXPECT_EQ(r.rc, 2);
  r = run({"margin-chart", "--help"});
  EXPECT_EQ(r.rc, 0);
}
