// vsc_stability in-process: the doc/interfaces.md contract (commands, JSON fields, exit status 2
// naming the flag or key, values starting with '-').
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sim_core/json.h"
#include "sim_testing/cli_run.h"
#include "vsc_delay/vsc_stability_cli.h"

namespace {
using sim_testing::CliRun;
CliRun run(std::vector<std::string> args) {
  return sim_testing::runCli(vsc_delay::runVscStability, "vsc_stability", std::move(args));
}
const std::string kUs = std::string(CONFIG_DIR) + "/vsc_understeer.yaml";
const std::string kOs = std::string(CONFIG_DIR) + "/vsc_oversteer.yaml";

// Member `key` of the JSON object in text `json`: a number (NaN when absent or null).
double field(const std::string& json, const std::string& key) {
  const sim_core::json::Json j = sim_core::json::parse(json);
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}
bool isNull(const std::string& json, const std::string& key) {
  const sim_core::json::Json j = sim_core::json::parse(json);
  return j.contains(key) && j[key].is_null();
}
// exactly one JSON object on stdout
bool oneObject(const std::string& s) {
  return !s.empty() && s.front() == '{' && s.find('\n') == s.size() - 1 && s[s.size() - 2] == '}';
}
}  // namespace

TEST(Cli, LinearOversteerReproducesThePaper) {
  const CliRun r = run({"linear", "--params", kOs, "--speed", "35", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(oneObject(r.out)) << r.out;
  EXPECT_NEAR(field(r.out, "u_cr"), 21.13, 0.005);
  EXPECT_NEAR(field(r.out, "tau_cr"), 0.691, 0.0005);
  for (const char* k : {"a11", "a12", "a21", "a22", "b0", "c0"})
    EXPECT_TRUE(std::isfinite(field(r.out, k))) << k;
  EXPECT_LT(field(r.out, "c0"), 0.0);
  const CliRun u = run({"linear", "--params=" + kUs, "--speed=35", "--json"});
  ASSERT_EQ(u.rc, 0);
  EXPECT_TRUE(isNull(u.out, "u_cr"));
  EXPECT_TRUE(isNull(u.out, "tau_cr"));
  EXPECT_NEAR(field(u.out, "understeer_moment"), -4867.3, 0.05);
}

TEST(Cli, EquilibriaRootsAndZetaMax) {
  const CliRun e =
      run({"equilibria", "--params", kOs, "--speed", "15", "--steer", "0.07", "--json"});
  ASSERT_EQ(e.rc, 0) << e.err;
  EXPECT_TRUE(oneObject(e.out));
  const sim_core::json::Json eq = sim_core::json::parse(e.out);
  std::set<std::string> types;
  for (const auto& q : eq["equilibria"]) types.insert(q["type"].get<std::string>());
  EXPECT_EQ(eq["model"], "pac2002");
  ASSERT_LT(eq["principal"].get<std::size_t>(), eq["equilibria"].size());
  EXPECT_EQ(types.count("saddle"), 1u);
  EXPECT_TRUE(std::any_of(types.begin(), types.end(),
                          [](const std::string& t) { return t.rfind("stable", 0) == 0; }));
  // negative gain value right after its flag
  const CliRun r = run({"roots", "--params", kUs, "--speed", "15", "--steer", "0.2", "--gains",
                        "-0.2,3", "--delay", "0.2", "--count", "4", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(oneObject(r.out));
  EXPECT_EQ(sim_core::json::parse(r.out)["stable"], true);
  EXPECT_EQ(sim_core::json::parse(r.out)["roots"].size(), 4u);
  EXPECT_EQ(field(r.out, "unstable_roots"), field(r.out, "stepan_count"));
  // linear, below tau_star: zeta_max equals eq. (41)
  const CliRun z =
      run({"zeta-max", "--params", kUs, "--speed", "35", "--linear", "--delay", "0.3", "--json"});
  ASSERT_EQ(z.rc, 0) << z.err;
  EXPECT_TRUE(oneObject(z.out));
  EXPECT_NEAR(field(z.out, "zeta_max"), field(z.out, "formula"), 1e-6);
  EXPECT_TRUE(std::isfinite(field(z.out, "kv")));
  EXPECT_TRUE(std::isfinite(field(z.out, "kr")));
}

TEST(Cli, BadInputExitsTwoNamingTheFlagOrKey) {
  struct Case {
    std::vector<std::string> args;
    std::string mention;
  };
  const std::vector<Case> cases = {
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1", "--delay", "0.1"}, "--gains"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,x", "--delay", "0.1"}, "--gains"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay", "-0.1"}, "--delay"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay", "nan"}, "--delay"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2"}, "--delay"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay", "0.1", "--bogus",
        "1"},
       "--bogus"},
      {{"linear", "--params", "/nonexistent.yaml", "--speed", "15"}, "file"},
      {{"linear", "--params", kUs, "--speed", "-3"}, "speed"},
      {{"equilibria", "--params", kUs, "--speed", "15", "--steer", "7"}, "steer"},
      {{"chart", "--params", kUs, "--speed", "15", "--delay", "0.1", "--kv", "0:1", "--kr", "0:1:3",
        "--out", "/tmp/x.csv"},
       "--kv"},
      {{"frobnicate"}, "frobnicate"},
      {{}, "command"},
      // every numeric flag has a range, named with the flag (the = form, negative values)
      {{"linear", "--params", kUs, "--speed=-3"}, "flag --speed = '-3': allowed (0, 100] m/s"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "-2e3,1", "--delay", "0.1"},
       "flag --gains = '-2e3,1': KV = -2e3 is out of range; allowed [-1000, 1000]"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay=61"},
       "flag --delay = '61': allowed [0, 60] s"},
      {{"roots", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay", "0.1", "--count",
        "0"},
       "flag --count = '0': allowed a whole number in [1, 100]"},
      {{"simulate", "--params", kUs, "--speed", "15", "--gains", "1,2", "--delay", "0.1", "--dt",
        "1", "--out", "/tmp/x.csv"},
       "flag --dt = '1': allowed [1e-05, 0.1] s"},
      {{"roots", "--params", kUs, "--speed", "15", "--speed", "16", "--gains", "1,2"},
       "flag --speed given twice"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.rc, 2) << c.mention << ": " << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  // a bad key in the parameter file is named
  const std::string bad = "/tmp/vsc_cli_bad_params.yaml";
  {
    std::ifstream in(kUs);
    std::ofstream out(bad);
    std::string line;
    while (std::getline(in, line)) out << (line.rfind("I_z:", 0) == 0 ? "I_z: -5" : line) << "\n";
  }
  const CliRun r = run({"linear", "--params", bad, "--speed", "15", "--json"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("I_z"), std::string::npos) << r.err;
  std::remove(bad.c_str());
}

TEST(Cli, MisspeltKeysInTheVehicleFileExitTwoWithTheNearestKey) {
  std::ifstream in(kUs);
  std::stringstream us;
  us << in.rdbuf();
  // The optional tyre scaling lambda_Cy misspelt (inside the tyre block), and the plant's own
  // tyre_model key, which the tool knows (and leaves to --linear).
  std::string text = us.str() + "tyre_model: linear\n", misspelt;
  const std::string path = "/tmp/vsc_cli_misspelt_params.yaml";
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line))
    misspelt += line + (line.rfind("tyre:", 0) == 0 ? "\n  lamda_Cy: 1.0" : "") + "\n";
  std::ofstream(path) << text;
  CliRun r = run({"linear", "--params", path, "--speed", "15", "--json"});
  EXPECT_EQ(r.rc, 0) << r.err;
  std::ofstream(path) << misspelt;
  r = run({"linear", "--params", path, "--speed", "15", "--json"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("unknown parameter key 'tyre/lamda_Cy' in " + path +
                       " (did you mean 'tyre/lambda_Cy'?)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  std::remove(path.c_str());
}

TEST(Cli, ChartCsvColumnsAndStepanCount) {
  const std::string out = "/tmp/vsc_cli_chart_test.csv";
  const CliRun r = run({"chart", "--params", kOs, "--speed", "35", "--linear", "--delay", "0.2",
                        "--kv", "-1:2:12", "--kr", "-5:15:10", "--out", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  std::ifstream f(out);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header, "kv,kr,max_re,unstable_roots");
  int rows = 0, stable = 0, unstable = 0;
  std::string line;
  while (std::getline(f, line)) {
    double kv, kr, mre;
    int n;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%d", &kv, &kr, &mre, &n), 4) << line;
    EXPECT_EQ(n == 0, mre < 0) << line;  // the two methods agree on stability
    stable += n == 0;
    unstable += n > 0;
    ++rows;
  }
  EXPECT_EQ(rows, 120);
  EXPECT_GT(stable, 0);
  EXPECT_GT(unstable, 0);
  EXPECT_NE(r.err.find("ETA"), std::string::npos);  // progress on stderr
  std::remove(out.c_str());
}
