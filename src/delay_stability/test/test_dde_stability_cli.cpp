// The dde_stability tool in-process (runDdeStability): roots --json of the example files against
// closed forms, --help, --set, and the exit status and message of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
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
  EXPECT_NE(r.out.find("dde_stability roots --system F"), std::string::npos);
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
  r = run({"chart"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("unknown command 'chart'"), std::string::npos) << r.err;
}
