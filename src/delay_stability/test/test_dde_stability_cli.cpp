// The dde_stability tool in-process (runDdeStability): roots, chart, boundary, delay-margin and
// margin-chart of the example files against closed forms (Lambert W; the Hopf and static curves
// and the delay margin of x' = a x + b x(t - tau) and of Wright's x' = -b x(t - tau)), their CSV
// and PNG files, --help, --set, and the exit status and message of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "delay_stability/dde_checks.h"
#include "delay_stability/dde_stability_cli.h"
#include "sim_core/json.h"

namespace {

const std::string kSystems = SYSTEMS_DIR;

struct ToolRun {
  int rc = -1;
  std::string out, err;
};

ToolRun run(std::vector<std::string> args) {
  args.insert(args.begin(), "dde_stability");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(&a[0]);
  std::ostringstream out, err;
  ToolRun r;
  r.rc = delay_stability::runDdeStability(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

using delay_stability::checks::kPi;
using delay_stability::checks::lambertW;

// A CSV file: its header line and its rows as numbers (strtod: inf, nan) or words.
struct Csv {
  std::string header;
  std::vector<std::vector<std::string>> rows;
  double at(std::size_t r, std::size_t c) const { return std::strtod(rows[r][c].c_str(), nullptr); }
};

Csv readCsv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  std::getline(f, c.header);
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> row(1);
    for (char ch : line) {
      if (ch == ',')
        row.emplace_back();
      else
        row.back() += ch;
    }
    c.rows.push_back(row);
  }
  return c;
}

std::string tmp(const std::string& name) { return testing::TempDir() + "/dde_cli_" + name; }

bool haveMatplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

bool nonEmptyFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  return f.good() && f.tellg() > 0;
}

// The roots a + W_k(b tau e^{-a tau}) / tau of x' = a x + b x(t - tau), branches -40..40.
std::vector<std::complex<double>> scalarRoots(double a, double b, double tau) {
  std::vector<std::complex<double>> r;
  for (int k = -40; k <= 40; ++k) r.push_back(a + lambertW(b * tau * std::exp(-a * tau), k) / tau);
  return r;
}

// Delay margin of x' = a x + b x(t - tau) (a + b < 0): arccos(-a / b) / sqrt(b^2 - a^2) when
// |b| > |a|, else infinite.
double scalarMargin(double a, double b) {
  if (std::abs(b) <= std::abs(a)) return INFINITY;
  return std::acos(-a / b) / std::sqrt(b * b - a * a);
}

}  // namespace

TEST(DdeStabilityCli, RootsJsonOfTheScalarFile) {
  // x' = a x + b x(t - tau) with a = -1, b = 0.5, tau = 2: the rightmost root is real,
  // a + W_0(b tau e^{-a tau}) / tau (Lambert W, principal branch).
  const ToolRun r = run({"roots", "--system", kSystems + "/scalar.yaml", "--set", "a=-1", "--set",
                         "b=0.5", "--set=tau=2", "--count", "4", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = sim_core::json::parse(r.out);
  const double want =
      (-1.0 + delay_stability::checks::lambertW(0.5 * 2 * std::exp(2.0), 0) / 2.0).real();
  EXPECT_NEAR(j.at("max_re").get<double>(), want, 1e-10 * (1 + std::abs(want)));
  ASSERT_EQ(j.at("roots").size(), 4u);
  EXPECT_NEAR(j.at("roots")[0].at("re").get<double>(), want, 1e-10);
  EXPECT_NEAR(j.at("roots")[0].at("im").get<double>(), 0.0, 1e-10);
  EXPECT_EQ(j.at("stable").get<bool>(), want < 0);
  EXPECT_EQ(j.at("unstable_roots").get<int>(), want < 0 ? 0 : 1);
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_GT(j.at("nodes").get<int>(), 0);
  EXPECT_LE(j.at("residual").get<double>(), 1e-9);
  EXPECT_FALSE(j.contains("equilibrium"));
  EXPECT_EQ(j.at("values").at("tau").get<double>(), 2.0);
}

TEST(DdeStabilityCli, RootsOfTheNeuralNetworkHaveItsEquilibrium) {
  const ToolRun r = run({"roots", "--system", kSystems + "/neural_network.yaml", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = sim_core::json::parse(r.out);
  ASSERT_EQ(j.at("equilibrium").size(), 2u);
  EXPECT_EQ(j.at("equilibrium")[0].get<double>(), 0.0);
  EXPECT_EQ(j.at("roots").size(), 6u);
  // Text output names the equilibrium too.
  const ToolRun t = run({"roots", "--system", kSystems + "/neural_network.yaml"});
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("max_re"), std::string::npos);
  EXPECT_NE(t.out.find("equilibrium 0 0"), std::string::npos);
}

TEST(DdeStabilityCli, HelpAndBadInput) {
  ToolRun r = run({"--help"});
  EXPECT_EQ(r.rc, 0);
  for (const char* c : {"roots", "chart", "boundary", "delay-margin", "margin-chart"})
    EXPECT_NE(r.out.find(std::string("dde_stability ") + c), std::string::npos) << c;
  r = run({"roots", "--help"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("--set NAME=VALUE"), std::string::npos);
  // Missing --system, unknown --set name, bad value: exit 2 naming the flag.
  r = run({"roots", "--json"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--system"), std::string::npos) << r.err;
  r = run({"roots", "--system", kSystems + "/scalar.yaml", "--set", "c=1"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("unknown name 'c'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a, b, tau"), std::string::npos) << r.err;
  r = run({"roots", "--system", kSystems + "/scalar.yaml", "--set", "a=x"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--set"), std::string::npos) << r.err;
  r = run({"roots", "--system", kSystems + "/scalar.yaml", "--set", "tau=-1"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("> 0"), std::string::npos) << r.err;
  // A bad file: exit 2 with the key and line.
  const std::string bad = testing::TempDir() + "/dde_cli_bad.yaml";
  std::ofstream(bad) << "states: [x]\ndelays: {tau: 1}\nA0: [[\"y\"]]\n";
  r = run({"roots", "--system", bad});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(bad + ":3: A0[0][0]: unknown name y"), std::string::npos) << r.err;
  r = run({"chart2"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("unknown command 'chart2'"), std::string::npos) << r.err;
}

TEST(DdeStabilityCli, EveryCommandHasItsHelp) {
  for (const char* c : {"chart", "boundary", "delay-margin", "margin-chart"}) {
    const ToolRun r = run({c, "--help"});
    EXPECT_EQ(r.rc, 0) << c;
    EXPECT_NE(r.out.find(std::string("dde_stability ") + c + " --system F"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("--json fields"), std::string::npos) << c;
  }
}

TEST(DdeStabilityCli, ChartOfTheScalarFileAgainstLambertW) {
  // a and b on the axes (tau = 1 from the file): max_re = a + Re W_0(b e^{-a}), omega its |Im|,
  // the unstable count that of the branches with Re > 0. No grid point lies on a boundary.
  const std::string out = tmp("chart.csv"), png = tmp("chart.png");
  std::remove(png.c_str());
  const bool plot = haveMatplotlib();
  std::vector<std::string> args = {"chart",
                                   "--system",
                                   kSystems + "/scalar.yaml",
                                   "--x",
                                   "a=-1.7:0.7:4",
                                   "--y",
                                   "b=-1.9:0.5:4",
                                   "--out",
                                   out,
                                   "--threads",
                                   "2",
                                   "--json"};
  if (plot) args.insert(args.end(), {"--png", png});
  const ToolRun r = run(args);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = sim_core::json::parse(r.out);
  EXPECT_EQ(j.at("points").get<int>(), 16);
  EXPECT_EQ(j.at("threads").get<int>(), 2);
  EXPECT_EQ(j.at("x").at("name").get<std::string>(), "a");
  EXPECT_EQ(j.at("y").at("n").get<int>(), 4);
  EXPECT_EQ(j.at("values").at("tau").get<double>(), 1.0);
  EXPECT_NE(r.err.find("chart: 16/16 points"), std::string::npos) << r.err;  // progress
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "a,b,max_re,unstable_roots,omega");
  ASSERT_EQ(c.rows.size(), 16u);
  int stable = 0;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) {
      const std::size_t row = static_cast<std::size_t>(4 * i + k);  // x outermost
      const double a = -1.7 + 0.8 * i, b = -1.9 + 0.8 * k;
      EXPECT_NEAR(c.at(row, 0), a, 1e-12);
      EXPECT_NEAR(c.at(row, 1), b, 1e-12);
      const auto roots = scalarRoots(a, b, 1.0);
      int unstable = 0;
      for (const auto& z : roots) unstable += z.real() > 1e-9;
      const std::complex<double> w0 = roots[40];
      EXPECT_NEAR(c.at(row, 2), w0.real(), 1e-9 * (1 + std::abs(w0))) << a << " " << b;
      EXPECT_NEAR(c.at(row, 4), std::abs(w0.imag()), 1e-9 * (1 + std::abs(w0))) << a << " " << b;
      EXPECT_EQ(c.at(row, 3), unstable) << a << " " << b;
      stable += unstable == 0;
    }
  EXPECT_EQ(j.at("stable_points").get<int>(), stable);
  EXPECT_GT(stable, 0);
  EXPECT_LT(stable, 16);
  if (plot) {
    EXPECT_TRUE(nonEmptyFile(png)) << r.err;
  }
}

TEST(DdeStabilityCli, ChartOverADelayOfTheWrightFile) {
  // Wright's x' = -b x(t - tau), tau = h in the file; on the axes b and the delay tau itself:
  // max_re = Re W_0(-b tau) / tau; unstable iff b tau > pi / 2 (one pair).
  const std::string out = tmp("chart_wright.csv");
  const ToolRun r = run({"chart", "--system", kSystems + "/wright.yaml", "--x", "tau=0.3:2.7:4",
                         "--y", "b=0.4:2.2:3", "--out", out, "--count", "2"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "tau,b,max_re,unstable_roots,omega");
  ASSERT_EQ(c.rows.size(), 12u);
  for (std::size_t row = 0; row < c.rows.size(); ++row) {
    const double tau = c.at(row, 0), b = c.at(row, 1);
    const std::complex<double> w0 = lambertW(-b * tau, 0) / tau;
    EXPECT_NEAR(c.at(row, 2), w0.real(), 1e-9 * (1 + std::abs(w0))) << tau << " " << b;
    EXPECT_EQ(c.at(row, 3), b * tau > kPi / 2 ? 2 : 0) << tau << " " << b;
  }
}

TEST(DdeStabilityCli, BoundaryOfTheScalarFileIsTheClosedForm) {
  // a and b in [-2, 1]^2 at tau = 1: the static line a + b = 0 and the Hopf curve
  // a = w cot(w tau), b = -w / sin(w tau), 0 < w tau < pi.
  const std::string out = tmp("boundary.csv"), png = tmp("boundary.png");
  std::remove(png.c_str());
  const bool plot = haveMatplotlib();
  std::vector<std::string> args = {
      "boundary", "--system", kSystems + "/scalar.yaml", "--x", "a=-2:1", "--y", "b=-2:1", "--out",
      out,        "--json"};
  if (plot) args.insert(args.end(), {"--png", png});
  const ToolRun r = run(args);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = sim_core::json::parse(r.out);
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "curve,kind,omega,a,b");
  ASSERT_GT(c.rows.size(), 20u);
  EXPECT_EQ(j.at("point_count").get<std::size_t>(), c.rows.size());
  EXPECT_GE(j.at("curves_static").get<int>(), 1);
  EXPECT_GE(j.at("curves_hopf").get<int>(), 1);
  EXPECT_EQ(j.at("window").at("a")[1].get<double>(), 1.0);
  int nstatic = 0, nhopf = 0;
  double bmin = 0;
  for (std::size_t row = 0; row < c.rows.size(); ++row) {
    const double w = c.at(row, 2), a = c.at(row, 3), b = c.at(row, 4);
    EXPECT_GE(a, -2 - 1e-12);
    EXPECT_LE(a, 1 + 1e-12);
    if (c.rows[row][1] == "static") {
      ++nstatic;
      EXPECT_EQ(w, 0.0);
      EXPECT_NEAR(a + b, 0.0, 1e-8) << a << " " << b;
    } else {
      ASSERT_EQ(c.rows[row][1], "hopf");
      ++nhopf;
      ASSERT_GT(w, 0.0);
      ASSERT_LT(w, kPi);
      EXPECT_NEAR(a, w / std::tan(w), 1e-8 * (1 + std::abs(a))) << w;
      EXPECT_NEAR(b, -w / std::sin(w), 1e-8 * (1 + std::abs(b))) << w;
      bmin = std::min(bmin, b);
    }
  }
  EXPECT_GT(nstatic, 2);
  EXPECT_GT(nhopf, 2);
  EXPECT_NEAR(bmin, -2.0, 1e-8);  // the Hopf curve ends on the window's edge b = -2
  if (plot) {
    EXPECT_TRUE(nonEmptyFile(png)) << r.err;
  }
}

TEST(DdeStabilityCli, BoundaryOfTheWrightFileHasEveryHopfBranch) {
  // D = lambda + b e^{-lambda h}: D(i w) = 0 at w = b, b h = pi / 2 + 2 pi k. In (b, h) in
  // [0.2, 3]^2 (b h up to 9): k = 0 and k = 1; no static branch (D(0) = b > 0).
  const std::string out = tmp("boundary_wright.csv");
  const ToolRun r = run({"boundary", "--system", kSystems + "/wright.yaml", "--x", "b=0.2:3", "--y",
                         "h=0.2:3", "--out", out, "--threads", "1"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "curve,kind,omega,b,h");
  bool k0 = false, k1 = false;
  for (std::size_t row = 0; row < c.rows.size(); ++row) {
    ASSERT_EQ(c.rows[row][1], "hopf");
    const double w = c.at(row, 2), b = c.at(row, 3), h = c.at(row, 4);
    EXPECT_NEAR(w, b, 1e-8 * (1 + b));
    const double k = (b * h - kPi / 2) / (2 * kPi);
    EXPECT_NEAR(k, std::round(k), 1e-8) << b << " " << h;
    k0 = k0 || std::round(k) == 0;
    k1 = k1 || std::round(k) == 1;
  }
  EXPECT_TRUE(k0);
  EXPECT_TRUE(k1);
}

TEST(DdeStabilityCli, BoundaryOverADelayHasItsCopies) {
  // a = -0.5 and (tau, b) in [0.2, 6] x [-3, -0.6]: the Hopf points satisfy
  // a = w cot(w tau) and b = -w / sin(w tau) up to w tau -> w tau + 2 pi k: the copies.
  const std::string out = tmp("boundary_tau.csv");
  const ToolRun r = run({"boundary", "--system", kSystems + "/scalar.yaml", "--x", "tau=0.2:6",
                         "--y", "b=-3:-0.6", "--out", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "curve,kind,omega,tau,b");
  ASSERT_GT(c.rows.size(), 10u);
  double turns = 0;
  for (std::size_t row = 0; row < c.rows.size(); ++row) {
    ASSERT_EQ(c.rows[row][1], "hopf");  // a + b = 0 needs b = 0.5, outside the window
    const double w = c.at(row, 2), tau = c.at(row, 3), b = c.at(row, 4);
    EXPECT_NEAR(-0.5, w * std::cos(w * tau) / std::sin(w * tau), 1e-8) << w << " " << tau;
    EXPECT_NEAR(b, -w / std::sin(w * tau), 1e-8 * (1 + std::abs(b))) << w << " " << tau;
    turns = std::max(turns, w * tau / (2 * kPi));
  }
  EXPECT_GT(turns, 1.0);  // a copy beyond the first crossing
}

TEST(DdeStabilityCli, DelayMarginOfTheScalarAndWrightFiles) {
  struct Case {
    double a, b;
  };
  for (const Case k : {Case{-0.5, -1.0}, Case{0.3, -2.0}, Case{-1.0, 0.5}, Case{-1.0, -0.5}}) {
    const ToolRun r =
        run({"delay-margin", "--system", kSystems + "/scalar.yaml", "--delay", "tau", "--set",
             "a=" + std::to_string(k.a), "--set", "b=" + std::to_string(k.b), "--json"});
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = sim_core::json::parse(r.out);
    const double want = scalarMargin(k.a, k.b);
    EXPECT_EQ(j.at("delay").get<std::string>(), "tau");
    EXPECT_TRUE(j.at("stable_without_delay").get<bool>());
    EXPECT_TRUE(j.contains("method"));
    if (std::isinf(want)) {
      EXPECT_TRUE(j.at("tau_margin").is_null()) << r.out;
    } else {
      EXPECT_NEAR(j.at("tau_margin").get<double>(), want, 1e-9 * want) << r.out;
      EXPECT_NEAR(j.at("omega").get<double>(), std::sqrt(k.b * k.b - k.a * k.a), 1e-9) << r.out;
      EXPECT_EQ(j.at("method").get<std::string>(), "crossing");
    }
  }
  // Unstable without the delay (a + b > 0): margin 0.
  ToolRun r = run({"delay-margin", "--system", kSystems + "/scalar.yaml", "--delay", "tau", "--set",
                   "a=1", "--set", "b=-0.5", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(sim_core::json::parse(r.out).at("tau_margin").get<double>(), 0.0);
  // Wright: pi / (2 b) at omega b; the text output.
  r = run({"delay-margin", "--system", kSystems + "/wright.yaml", "--delay", "tau", "--set", "b=2",
           "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = sim_core::json::parse(r.out);
  EXPECT_NEAR(j.at("tau_margin").get<double>(), kPi / 4, 1e-10);
  EXPECT_NEAR(j.at("omega").get<double>(), 2.0, 1e-10);
  EXPECT_EQ(j.at("values").at("b").get<double>(), 2.0);
  r = run({"delay-margin", "--system", kSystems + "/wright.yaml", "--delay", "tau"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("tau_margin 1.5707963"), std::string::npos) << r.out;
}

TEST(DdeStabilityCli, MarginChartOfTheScalarFile) {
  const std::string out = tmp("margin.csv"), png = tmp("margin.png");
  std::remove(png.c_str());
  const bool plot = haveMatplotlib();
  std::vector<std::string> args = {"margin-chart",  "--system", kSystems + "/scalar.yaml",
                                   "--delay",       "tau",      "--x",
                                   "a=-0.9:-0.3:3", "--y",      "b=-2:-0.5:4",
                                   "--out",         out,        "--levels",
                                   "1,2",           "--json"};
  if (plot) args.insert(args.end(), {"--png", png});
  const ToolRun r = run(args);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = sim_core::json::parse(r.out);
  EXPECT_EQ(j.at("points").get<int>(), 12);
  EXPECT_EQ(j.at("delay").get<std::string>(), "tau");
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "a,b,tau_margin,omega,delay_helps");
  ASSERT_EQ(c.rows.size(), 12u);
  int every = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 4; ++k) {
      const std::size_t row = static_cast<std::size_t>(4 * i + k);
      const double a = -0.9 + 0.3 * i, b = -2 + 0.5 * k;
      EXPECT_NEAR(c.at(row, 0), a, 1e-12);
      EXPECT_NEAR(c.at(row, 1), b, 1e-12);
      const double want = scalarMargin(a, b);
      if (std::isinf(want)) {
        ++every;
        EXPECT_TRUE(std::isinf(c.at(row, 2))) << a << " " << b;
      } else {
        EXPECT_NEAR(c.at(row, 2), want, 1e-9 * want) << a << " " << b;
        EXPECT_NEAR(c.at(row, 3), std::sqrt(b * b - a * a), 1e-9) << a << " " << b;
      }
    }
  EXPECT_EQ(every, 2);  // |b| < |a|: a = -0.9 and -0.6 at b = -0.5
  EXPECT_EQ(j.at("stable_every_tau").get<int>(), every);
  if (plot) {
    EXPECT_TRUE(nonEmptyFile(png)) << r.err;
  }
}

TEST(DdeStabilityCli, MarginChartOfWrightIgnoresTheVariedDelaysExpression) {
  // tau = h in the file, but the margin of tau is over tau itself: pi / (2 b) at every h.
  const std::string out = tmp("margin_wright.csv");
  const ToolRun r = run({"margin-chart", "--system", kSystems + "/wright.yaml", "--delay", "tau",
                         "--x", "b=0.5:2:4", "--y", "h=0.5:1.5:2", "--out", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  const Csv c = readCsv(out);
  EXPECT_EQ(c.header, "b,h,tau_margin,omega,delay_helps");
  ASSERT_EQ(c.rows.size(), 8u);
  for (std::size_t row = 0; row < c.rows.size(); ++row)
    EXPECT_NEAR(c.at(row, 2), kPi / (2 * c.at(row, 0)), 1e-9) << row;
}

TEST(DdeStabilityCli, BadAxesDelaysAndFlags) {
  const std::string sc = kSystems + "/scalar.yaml", out = tmp("bad.csv");
  struct Bad {
    std::vector<std::string> args;
    std::vector<std::string> says;  // every one in the message
  };
  const std::vector<Bad> cases = {
      {{"chart", "--system", sc, "--y", "b=0:1:3", "--out", out}, {"--x"}},
      {{"chart", "--system", sc, "--x", "a", "--y", "b=0:1:3", "--out", out},
       {"--x", "NAME=A:B:N"}},
      {{"chart", "--system", sc, "--x", "c=0:1:3", "--y", "b=0:1:3", "--out", out},
       {"--x", "unknown name 'c'", "a, b, tau"}},
      {{"chart", "--system", sc, "--x", "a=0:1", "--y", "b=0:1:3", "--out", out}, {"--x"}},
      {{"chart", "--system", sc, "--x", "a=1:0:3", "--y", "b=0:1:3", "--out", out}, {"--x"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "a=0:1:3", "--out", out},
       {"--x and --y", "'a'"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "b=0:1:3", "--set", "b=1", "--out", out},
       {"--set", "--y"}},
      {{"chart", "--system", sc, "--x", "tau=0:2:3", "--y", "b=0:1:3", "--out", out},
       {"--x", "delay", "> 0"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "b=0:1:3", "--out", out, "--threads",
        "0"},
       {"--threads"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "b=0:1:3", "--out", out, "--count", "0"},
       {"--count"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "b=0:1:3", "--out",
        "/nonexistent/dir/c.csv"},
       {"--out"}},
      {{"chart", "--system", sc, "--x", "a=0:1:3", "--y", "b=0:1:3"}, {"--out"}},
      {{"boundary", "--system", sc, "--x", "a=1:1", "--y", "b=0:1", "--out", out},
       {"--x", "A < B"}},
      {{"boundary", "--system", sc, "--x", "a=0:1", "--y", "tau=-1:1", "--out", out},
       {"--y", "> 0"}},
      {{"boundary", "--system", sc, "--x", "a=0:1", "--y", "q=0:1", "--out", out},
       {"--y", "unknown name 'q'"}},
      {{"delay-margin", "--system", sc, "--delay", "a"}, {"--delay", "not a delay", "tau"}},
      {{"delay-margin", "--system", sc}, {"--delay"}},
      {{"delay-margin", "--system", sc, "--delay", "tau", "--set", "z=1"},
       {"--set", "unknown name 'z'"}},
      {{"margin-chart", "--system", sc, "--delay", "tau", "--x", "tau=0.1:1:3", "--y", "b=0:1:3",
        "--out", out},
       {"--delay and --x"}},
      {{"margin-chart", "--system", sc, "--delay", "b", "--x", "a=0:1:3", "--y", "tau=1:2:3",
        "--out", out},
       {"--delay", "not a delay", "tau"}},
      {{"margin-chart", "--system", sc, "--delay", "tau", "--x", "a=-1:0:3", "--y", "b=-2:-1:3",
        "--out", out, "--levels", "0"},
       {"--levels"}},
  };
  for (const Bad& b : cases) {
    const ToolRun r = run(b.args);
    std::string cmd;
    for (const auto& s : b.args) cmd += s + " ";
    EXPECT_EQ(r.rc, 2) << cmd << "\n" << r.err;
    for (const auto& s : b.says)
      EXPECT_NE(r.err.find(s), std::string::npos) << cmd << "\n" << r.err;
  }
  // A delay that enters no term.
  const std::string two = tmp("two_delays.yaml");
  std::ofstream(two) << "states: [x]\nparameters: {a: -1}\ndelays: {tau: 1, sigma: 2}\n"
                        "A0: [[\"a\"]]\nA:\n  tau: [[-0.5]]\n";
  const ToolRun r = run({"delay-margin", "--system", two, "--delay", "sigma"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--delay = 'sigma'"), std::string::npos) << r.err;
}
