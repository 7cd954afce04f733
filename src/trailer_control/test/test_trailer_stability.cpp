// Tests of the car-trailer stability analysis (trailer_stability.h) and of the trailer_stability
// tool (in-process). Expectations are independent of the code under test: a direct simulation of
// the sampled-data loop, the filtered characteristic determinant, paper 003's eq. (41), grids,
// symmetry of the two thread layouts, a converged 100-node reference.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "delay_stability/dde_checks.h"
#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/system_file.h"
#include "sim_core/json.h"
#include "sim_testing/cli_run.h"
#include "trailer_control/trailer_stability.h"
#include "trailer_control/trailer_stability_cli.h"

using namespace trailer_control;
using cd = std::complex<double>;
using trailer_model::CarTrailerParams;

namespace {

const std::string kFull = std::string(VEHICLE_CONFIG_DIR) + "/car_trailer_full.yaml";
const std::string kRig = std::string(VEHICLE_CONFIG_DIR) + "/rig_1to10.yaml";

using sim_testing::CliRun;
CliRun cli(std::vector<std::string> args) {
  return sim_testing::runCli(runTrailerStability, "trailer_stability", std::move(args));
}

using sim_core::json::Json;

// Member `key` of the JSON object in text j, a number (NaN when absent or null).
double jsonNumber(const std::string& j, const std::string& key) {
  const Json d = sim_core::json::parse(j);
  return d.contains(key) && d[key].is_number() ? d[key].get<double>() : std::nan("");
}

std::string tempFile(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/trailer_stability_test_" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

// The exact sample-and-hold map against a direct simulation of the sampled-data loop with the
// held command switching at j T_s + tau (RK4 with steps aligned to the switching instants).
TEST(TrailerStability, SampledMapMatchesSimulation) {
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  for (double tau : {0.0, 0.03, 0.05, 0.12}) {
    const double Ts = 0.05;
    LoopOptions o;
    o.tau = tau;
    const delay_stability::RankOneDde s = m.closedLoop({-0.6, 6.0, 10.0}, o);
    const Eigen::MatrixXd F = sampledMap(s, Ts);
    const int n = 6, d = static_cast<int>(std::floor(tau / Ts + 1e-12));
    ASSERT_EQ(F.rows(), n + d + 1);
    // Initial state, zero history of samples.
    Eigen::VectorXd X = Eigen::VectorXd::Zero(F.rows());
    X.head(n) << 0.1, -0.05, 0.02, 0.3, 0.05, -0.1;
    Eigen::VectorXd x = X.head(n);
    std::vector<double> samples;  // m_j
    auto rhs = [&](const Eigen::VectorXd& z, double u) {
      return Eigen::VectorXd(s.A * z + s.b * u);
    };
    const int periods = 12;
    for (int j = 0; j < periods; ++j) {
      samples.push_back(s.k.dot(x));
      // command on [j Ts, (j+1) Ts): sample index with t - tau in its hold interval
      const double t0 = j * Ts;
      const double tr = tau - d * Ts;  // switch time inside the period
      auto held = [&](double t) {
        const int idx = static_cast<int>(std::floor((t - tau) / Ts + 1e-9));
        return (idx >= 0 && idx < static_cast<int>(samples.size())) ? samples[idx] : 0.0;
      };
      const double cuts[3] = {t0, t0 + tr, t0 + Ts};
      for (int seg = 0; seg < 2; ++seg) {
        const double a = cuts[seg], b = cuts[seg + 1];
        if (b - a <= 0) continue;
        const double u = held(0.5 * (a + b));
        const int steps = 200;
        const double h = (b - a) / steps;
        for (int q = 0; q < steps; ++q) {
          const Eigen::VectorXd k1 = rhs(x, u), k2 = rhs(x + 0.5 * h * k1, u),
                                k3 = rhs(x + 0.5 * h * k2, u), k4 = rhs(x + h * k3, u);
          x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
      }
      X = F * X;
      EXPECT_LT((X.head(n) - x).norm(), 1e-9 * (1 + x.norm())) << "tau " << tau << " j " << j;
    }
  }
}

TEST(TrailerStability, SampledSpectrumTendsToContinuous) {
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  LoopOptions c, sd;
  c.tau = 0.0;
  sd.T_s = 1e-4;
  const double a = m.maxRe({-0.6566, 6.182, 10}, c), b = m.maxRe({-0.6566, 6.182, 10}, sd);
  EXPECT_NEAR(a, b, 1e-3);
  // Zero-order hold with period T_s acts like a delay of about T_s / 2.
  LoopOptions hold, half;
  hold.T_s = 0.02;
  half.tau = 0.01;
  EXPECT_NEAR(m.maxRe({-0.6566, 6.182, 10}, hold), m.maxRe({-0.6566, 6.182, 10}, half), 5e-3);
}

// With the filter, the roots satisfy det(lambda I - A - b k^T e^{-lambda tau} / (1 + lambda T_f)).
TEST(TrailerStability, FilteredRootsSatisfyFilteredCharacteristic) {
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  const auto& lin = m.linearisation();
  LoopOptions o;
  o.tau = 0.08;
  o.T_f = 0.05;
  const TrailerGains g{-0.7, 6.5, 10};
  const delay_stability::Spectrum s = m.spectrum(g, o, 6);
  ASSERT_TRUE(s.converged);
  const Eigen::VectorXd k = trailer_model::feedbackRow(g.P_Y, g.P_psi1, g.P_psi2);
  for (const cd& z : s.roots) {
    const cd gain = std::exp(-z * o.tau) / (1.0 + z * o.T_f);
    Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(6, 6) - lin.A.cast<cd>() -
                         gain * (lin.b * k.transpose()).cast<cd>();
    double sc = 1;
    for (int i = 0; i < 6; ++i) sc *= M.row(i).norm();
    EXPECT_LT(std::abs(M.determinant()) / sc, 1e-10) << z;
  }
}

TEST(TrailerStability, ChartMatchesPointsAndReferenceAndThreads) {
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  LoopOptions o;
  o.tau = 0.1;
  const delay_stability::GridAxis py{-2.0, 0.5, 9}, p1{-2.0, 20.0, 9};
  ChartOptions one, two;
  one.threads = 1;
  two.threads = 2;
  long calls = 0;
  two.progress = [&](long done, long total) {
    ++calls;
    EXPECT_LE(done, total);
  };
  const auto a = stabilityChart(m, 10.0, py, p1, o, one);
  const auto b = stabilityChart(m, 10.0, py, p1, o, two);
  ASSERT_EQ(a.size(), 81u);
  EXPECT_EQ(calls, 9);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].max_re, b[i].max_re);
    EXPECT_EQ(a[i].unstable, b[i].unstable);
    delay_stability::RootOptions ref;
    ref.nodes = 100;
    ref.count = 1;
    const delay_stability::RankOneDde s = m.closedLoop({a[i].P_Y, a[i].P_psi1, 10.0}, o);
    EXPECT_NEAR(a[i].max_re, rightmostRoots(s, ref).max_re, 1e-9) << a[i].P_Y << " " << a[i].P_psi1;
    // static boundary: P_Y = 0 has the zero root
    if (a[i].P_Y == 0.0) {
      EXPECT_GE(a[i].max_re, -1e-9);
    }
  }
  // row-major, P_Y outer
  EXPECT_DOUBLE_EQ(a[1].P_psi1, p1.at(1));
  EXPECT_DOUBLE_EQ(a[9].P_Y, py.at(1));
}

// The rig of Fig. 5: the delay (and the filter) shrink the stable domain.
TEST(TrailerStability, DelayShrinksRigStableDomain) {
  const TrailerStability m(CarTrailerParams::table2(), -0.3);
  const delay_stability::GridAxis py{-12.0, 0.0, 13}, p1{-2.0, 10.0, 13};
  auto stableCount = [&](const LoopOptions& o) {
    int c = 0;
    for (const auto& p : stabilityChart(m, 10.0, py, p1, o)) c += p.unstable == 0 && p.max_re < 0;
    return c;
  };
  LoopOptions none, delayed, filtered;
  delayed.tau = 0.05;
  filtered.tau = 0.05;
  filtered.T_f = 0.05;
  const int n0 = stableCount(none), n1 = stableCount(delayed), n2 = stableCount(filtered);
  EXPECT_GT(n0, 0);
  EXPECT_LT(n1, n0);
  EXPECT_LE(n2, n1);
}

// Paper 003, eq. (41): the optimiser reaches zeta_max (triple root) for the 2-state loop.
TEST(Optimiser, ReachesEq41ForTwoStateLoop) {
  const double m = 1475, Iz = 2400, a = 1.206, bb = 1.434, Cf = 121778, Cr = 105810, u = 15;
  Eigen::Matrix2d A;
  A << -(Cf + Cr) / (m * u), -(u + (Cf * a - Cr * bb) / (m * u)), -(Cf * a - Cr * bb) / (Iz * u),
      -(Cf * a * a + Cr * bb * bb) / (Iz * u);
  const double b0 = A.trace(), c0 = A.determinant(), tau = 0.2;
  const double zeta = (-tau * b0 + 4 - std::sqrt(tau * tau * (b0 * b0 - 4 * c0) + 8)) / (2 * tau);
  auto sys = [&](double kv, double kr) {
    delay_stability::RankOneDde s;
    s.A = A;
    s.b = Eigen::Vector2d(0, 1);
    s.k = Eigen::Vector2d(kv, -kr);
    s.tau = tau;
    return s;
  };
  delay_stability::MaxReProblem p;
  p.f = [&](double kv, double kr) { return rightmostRoots(sys(kv, kr)).max_re; };
  p.roots = [&](double kv, double kr) { return rightmostRoots(sys(kv, kr)).roots; };
  p.characteristic = [&](double kv, double kr, cd l) { return characteristic(sys(kv, kr), l); };
  const delay_stability::OptimumResult r = minimiseMaxRe(p, {-200.0, 200.0, -50.0, 50.0});
  EXPECT_NEAR(r.f, -zeta, 1e-9 * (1 + zeta)) << r.refinement;
  EXPECT_NEAR(r.f_engine, -zeta, 1e-5 * (1 + zeta));
  // The Nelder-Mead stage alone is close but not exact (the optimum is non-Lipschitz).
  delay_stability::MaxReProblem nm;
  nm.f = p.f;
  const delay_stability::OptimumResult q = minimiseMaxRe(nm, {-200.0, 200.0, -50.0, 50.0});
  EXPECT_NEAR(q.f, -zeta, 1e-3 * (1 + zeta));
  EXPECT_GE(q.f, r.f - 1e-6);
}

// The trailer: the optimum is better than every point of a fine grid and than the paper's point;
// the active roots form a real triple root (multiplicity-induced dominancy).
TEST(Optimiser, TrailerOptimumBeatsGridAndPaperPoint) {
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  const LoopOptions o;
  const delay_stability::Box2 box = defaultGainBox();
  const delay_stability::OptimumResult r = optimiseGains(m, 10.0, o, box);
  const double paper = m.maxRe({-0.6566, 6.182, 10}, o);
  EXPECT_LT(r.f, paper);
  double gridBest = 1e300;
  for (int i = 0; i <= 60; ++i)
    for (int j = 0; j <= 60; ++j)
      gridBest = std::min(gridBest, m.maxRe({box.x_lo + (box.x_hi - box.x_lo) * i / 60.0,
                                             box.y_lo + (box.y_hi - box.y_lo) * j / 60.0, 10},
                                            o));
  EXPECT_LT(r.f, gridBest);
  const delay_stability::Spectrum s = m.spectrum({r.x, r.y, 10}, o, 6);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.roots[i].real(), r.f, 1e-4);
  EXPECT_LT(s.roots[3].real(), r.f - 1.0);
  std::printf(
      "[ info ] optimum P_Y = %.8f, P_psi1 = %.8f, max_re = %.10f (%s); paper point "
      "max_re = %.10f\n",
      r.x, r.y, r.f, r.refinement.c_str(), paper);
}

TEST(Cli, RootsJson) {
  const CliRun r = cli({"roots", "--params", kFull, "--speed", "-1", "--gains", "-0.6566,6.182,10",
                        "--delay", "0.1", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find('{'), 0u);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  const Json j = sim_core::json::parse(r.out);
  ASSERT_TRUE(j["roots"].is_array());
  ASSERT_EQ(j["roots"].size(), 6u);  // --count's default
  EXPECT_TRUE(j["roots"][0]["re"].is_number());
  EXPECT_EQ(j["stable"], true);
  EXPECT_EQ(j["delay"].get<double>(), 0.1);
  EXPECT_EQ(j["Ppsi2"].get<double>(), 10.0);
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  LoopOptions o;
  o.tau = 0.1;
  EXPECT_NEAR(jsonNumber(r.out, "max_re"), m.maxRe({-0.6566, 6.182, 10}, o), 1e-12);
  // --flag=value form, --count
  const CliRun e = cli({"roots", "--params=" + kFull, "--speed=-1", "--gains=-0.6566,6.182,10",
                        "--count=3", "--json"});
  ASSERT_EQ(e.rc, 0) << e.err;
  EXPECT_EQ(sim_core::json::parse(e.out)["roots"].size(), 3u);
}

TEST(Cli, ChartWritesCsv) {
  const std::string out = "/tmp/trailer_stability_test_chart.csv";
  const CliRun r =
      cli({"chart", "--params", kRig, "--speed", "-0.3", "--ppsi2", "10", "--py", "-10:0:5",
           "--ppsi1", "-2:10:4", "--delay", "0.02", "--out", out, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "PY,Ppsi1,max_re,unstable_roots");
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 20);
  EXPECT_EQ(jsonNumber(r.out, "points"), 20);
  EXPECT_NE(r.err.find("ETA"), std::string::npos);
}

TEST(Cli, OptimizeJson) {
  const CliRun r = cli({"optimize", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const TrailerStability m(CarTrailerParams::table1(), -1.0);
  EXPECT_LT(jsonNumber(r.out, "max_re"), m.maxRe({-0.6566, 6.182, 10}, {}));
  EXPECT_LT(jsonNumber(r.out, "PY"), 0.0);
}

TEST(Cli, BadArgumentsExitTwoNamingTheFlag) {
  struct C {
    std::vector<std::string> args;
    std::string mention;
  };
  const std::string g = "-0.6,6,10";
  const std::vector<C> cases = {
      {{}, "command"},
      {{"rots"}, "rots"},
      {{"roots", "--speed", "-1", "--gains", g}, "--params"},
      {{"roots", "--params", kFull, "--gains", g}, "--speed"},
      {{"roots", "--params", kFull, "--speed", "0", "--gains", g}, "--speed"},
      {{"roots", "--params", kFull, "--speed", "abc", "--gains", g}, "--speed"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", "1,2"}, "--gains"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", "1,nan,3"}, "--gains"},
      // far outside the controller's gain range [-1000, 1000] (it ended in "charPoly:
      // eigenvalues failed", exit 1)
      {{"delay-margin", "--params", kFull, "--speed", "-1", "--gains", "-0.6566,6.182,1e308"},
       "flag --gains = '-0.6566,6.182,1e308': Ppsi2 = 1e308 is out of range; allowed [-1000, "
       "1000]"},
      {{"roots", "--params", kFull, "--speed", "-1e3", "--gains", g},
       "--speed = '-1e3': allowed"
       " [-100, 100] m/s"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--delay=61"},
       "--delay = '61': allowed [0, 60] s"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--sample", "2"},
       "--sample = '2': allowed [0, 1] s"},
      {{"margin-chart", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "0:1:3",
        "--ppsi1", "0:1:3", "--levels", "0.1,0", "--out", "/tmp/x.csv"},
       "--levels = '0.1,0': 0 is out of range; allowed (0, 100]"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", "-1001,6,10"}, "[-1000, 1000]"},
      {{"optimize", "--params", kFull, "--speed", "-1", "--ppsi2", "-2e3"}, "--ppsi2"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--delay", "-0.1"}, "delay"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--delay", "inf"}, "--delay"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--filter", "-1"}, "filter"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--count", "0"}, "--count"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--bogus", "1"}, "--bogus"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains"}, "--gains"},
      {{"roots", "--params", kFull, "--speed", "-1", "--gains", g, "--json=1"}, "--json"},
      {{"chart", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "1:2", "--ppsi1",
        "0:1:3", "--out", "/tmp/x.csv"},
       "py"},
      {{"chart", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "0:1:3", "--ppsi1",
        "0:1:3"},
       "--out"},
      {{"roots", "--params", "/nonexistent.yaml", "--speed", "-1", "--gains", g}, "nonexistent"},
  };
  for (const C& c : cases) {
    const CliRun r = cli(c.args);
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos)
        << "expected '" << c.mention << "' in: " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(Cli, BadParameterFilesExitTwoNamingTheKey) {
  std::ifstream in(kFull);
  std::stringstream full;
  full << in.rdbuf();
  std::string noCT, negMass, nanJ2;
  std::istringstream lines(full.str());
  std::string l;
  while (std::getline(lines, l)) {
    if (l.rfind("C_T", 0) != 0) noCT += l + "\n";
    negMass += (l.rfind("m1:", 0) == 0 ? std::string("m1: -1300.0") : l) + "\n";
    nanJ2 += (l.rfind("J2:", 0) == 0 ? std::string("J2: .nan") : l) + "\n";
  }
  for (const auto& c : std::vector<std::pair<std::string, std::string>>{
           {noCT, "C_T"}, {negMass, "m1"}, {nanJ2, "J2"}, {"m1: [1, 2\n", "file"}}) {
    const std::string path = tempFile(c.second + ".yaml", c.first);
    const CliRun r = cli({"roots", "--params", path, "--speed", "-1", "--gains", "-0.6,6,10"});
    EXPECT_EQ(r.rc, 2) << c.second;
    EXPECT_NE(r.err.find(c.second), std::string::npos) << r.err;
  }
}

TEST(Cli, MisspeltVehicleKeysExitTwoWithTheNearestKey) {
  std::ifstream in(kFull);
  std::stringstream full;
  full << in.rdbuf();
  // An extra key one edit from C_T.
  const std::string p1 = tempFile("extra_key.yaml", full.str() + "C_TT: 1.0\n");
  CliRun r = cli({"roots", "--params", p1, "--speed", "-1", "--gains", "-0.6,6,10"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("unknown parameter key 'C_TT' in " + p1 + " (did you mean 'C_T'?)"),
            std::string::npos)
      << r.err;
  // A key far from every vehicle key: the allowed keys are listed.
  const std::string p3 = tempFile("far_key.yaml", full.str() + "wheelbase: 2.7\n");
  r = cli({"roots", "--params", p3, "--speed", "-1", "--gains", "-0.6,6,10"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("unknown parameter key 'wheelbase'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("allowed: 'b', 'C_F', 'C_R', 'C_T', 'e_f'"), std::string::npos) << r.err;
}

// delay_stability's system file of paper 000's continuous loop (systems/car_trailer.yaml: M, D
// and the rank-one delayed feedback written as expressions of Table 1) gives the roots of
// TrailerStability::closedLoop, on the generic several-delay engine, to 1e-9.
TEST(TrailerSystemFile, FileGivesTheVehicleToolsRoots) {
  const delay_stability::SystemFile f =
      delay_stability::SystemFile::load(std::string(SYSTEMS_DIR) + "/car_trailer.yaml");
  const CarTrailerParams p = CarTrailerParams::table1();
  const std::pair<const char*, double> table[] = {
      {"m1", p.m1}, {"m2", p.m2},   {"J1", p.J1},   {"J2", p.J2},   {"e_f", p.e_f}, {"e_r", p.e_r},
      {"b", p.b},   {"l_c", p.l_c}, {"l_2", p.l_2}, {"C_F", p.C_F}, {"C_R", p.C_R}, {"C_T", p.C_T}};
  for (const auto& kv : table) EXPECT_EQ(f.defaults().at(kv.first), kv.second) << kv.first;
  struct Case {
    double V, P_Y, P_psi1, P_psi2, tau;
  };
  const Case cases[] = {{-1.0, -0.6566, 6.182, 10.0, 0.1},
                        {-1.0, -0.3, 4.0, 10.0, 0.3},
                        {-2.5, -0.5, 5.0, 8.0, 0.05},
                        {3.0, 0.2, -1.0, 2.0, 0.2}};
  for (const Case& c : cases) {
    const std::string what = "V=" + std::to_string(c.V) + " tau=" + std::to_string(c.tau);
    LoopOptions o;
    o.tau = c.tau;
    const delay_stability::Spectrum ref =
        TrailerStability(p, c.V).spectrum({c.P_Y, c.P_psi1, c.P_psi2}, o, 6);
    const delay_stability::MultiDelayResult r =
        delay_stability::rightmostRoots(f.at({{"V", c.V},
                                              {"P_Y", c.P_Y},
                                              {"P_psi1", c.P_psi1},
                                              {"P_psi2", c.P_psi2},
                                              {"tau", c.tau}})
                                            .dde);
    ASSERT_TRUE(r.converged && ref.converged) << what;
    ASSERT_EQ(r.roots.size(), 6u) << what;
    EXPECT_NEAR(r.max_re, ref.max_re, 1e-9 * (1 + std::abs(ref.max_re))) << what;
    EXPECT_EQ(r.unstable, ref.unstable) << what;
    EXPECT_LE(delay_stability::checks::rootSetMismatch(ref.roots, r.roots), 1e-9) << what;
  }
}
