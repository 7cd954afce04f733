// Sweeps, Monte Carlo, shards, sidecars and merge of trailer_batch, and the tool's exit codes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sim_core/json.h"
#include "sim_testing/cli_run.h"
#include "trailer_control/batch.h"
#include "trailer_control/trailer_batch_cli.h"

namespace trailer_control {
namespace {

const std::string kVehicle = std::string(VEHICLE_CONFIG_DIR) + "/car_trailer_full.yaml";

using Tool = sim_testing::CliRun;
Tool tool(std::vector<std::string> args) {
  return sim_testing::runCli(runTrailerBatch, "trailer_batch", std::move(args));
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/test_batch_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string path(const std::string& f) const { return dir_ + "/" + f; }
  std::string dir_;
};

TEST(Shards, ContiguousBlocksCoverEveryRowOnce) {
  for (long rows : {0L, 1L, 7L, 100L, 10001L}) {
    for (int N : {1, 2, 3, 4, 7, 16}) {
      long next = 0;
      for (int K = 1; K <= N; ++K) {
        const RowRange r = shardRange(rows, K, N);
        EXPECT_EQ(r.begin, next);
        EXPECT_GE(r.end, r.begin);
        EXPECT_LE(r.end - r.begin, rows / N + 1);
        next = r.end;
      }
      EXPECT_EQ(next, rows);
    }
  }
  EXPECT_THROW(shardRange(10, 0, 4), std::invalid_argument);
  EXPECT_THROW(shardRange(10, 5, 4), std::invalid_argument);
}

TEST(Sweep, FirstAxisOutermost) {
  std::vector<SweepAxis> axes = {{"PY", {-1.0, 0.0, 3}}, {"Ppsi1", {5.0, 6.0, 2}}};
  ASSERT_EQ(sweepRows(axes), 6);
  const double expect[6][2] = {{-1, 5}, {-1, 6}, {-0.5, 5}, {-0.5, 6}, {0, 5}, {0, 6}};
  for (int r = 0; r < 6; ++r) {
    const auto v = sweepValues(axes, r);
    EXPECT_EQ(v[0], expect[r][0]);
    EXPECT_EQ(v[1], expect[r][1]);
  }
  LoopParamMaps m;
  EXPECT_THROW(setVariable(m, "Ppsi3", 1.0), sim_core::ParamError);
  setVariable(m, "speed", -2.0);
  EXPECT_EQ(m.plant.numbers.at("V"), -2.0);
  EXPECT_EQ(m.controller.numbers.at("V"), -2.0);
}

TEST(MonteCarlo, SampleDependsOnlyOnSeedAndIndex) {
  const std::vector<Perturbation> ps = {{"C_F", 0.2}, {"m2", 0.1}};
  const std::vector<double> nominal = {20000.0, 400.0};
  const McSample a = drawSample(42, 17, ps, nominal, Distribution::kUniform);
  for (long j = 0; j < 100; ++j) drawSample(42, j, ps, nominal, Distribution::kUniform);
  const McSample b = drawSample(42, 17, ps, nominal, Distribution::kUniform);
  EXPECT_EQ(a.values, b.values);
  EXPECT_NE(a.values, drawSample(42, 18, ps, nominal, Distribution::kUniform).values);
  EXPECT_NE(a.values, drawSample(43, 17, ps, nominal, Distribution::kUniform).values);
  // Uniform: within nominal (1 +- rel), mean nominal, variance rel^2 / 3 (relative).
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const McSample s = drawSample(7, i, ps, nominal, Distribution::kUniform);
    const double x = s.values[0] / nominal[0] - 1.0;
    EXPECT_LE(std::fabs(x), 0.2);
    EXPECT_LE(std::fabs(s.values[1] / nominal[1] - 1.0), 0.1);
    EXPECT_EQ(s.redraws, 0);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.2 / std::sqrt(3.0 * n));
  EXPECT_NEAR(sum2 / n, 0.04 / 3.0, 0.002);
}

TEST(MonteCarlo, NormalRedrawsNonPositiveValues) {
  // rel = 1: P(1 + z <= 0) = P(z <= -1) = 0.1587 per draw; every value stays > 0 and the
  // redraws are counted: expected 0.1587 / (1 - 0.1587) = 0.1886 per sample.
  const std::vector<Perturbation> ps = {{"C_T", 1.0}};
  long redraws = 0;
  const int n = 20000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const McSample s = drawSample(1, i, ps, {20000.0}, Distribution::kNormal);
    EXPECT_GT(s.values[0], 0.0);
    redraws += s.redraws;
    sum += s.values[0];
  }
  EXPECT_NEAR(static_cast<double>(redraws) / n, 0.1886, 0.012);
  // rel = 0.1: the sample mean is nominal, the standard deviation 0.1 nominal.
  double m = 0, v = 0;
  for (int i = 0; i < n; ++i) {
    const double x = drawSample(2, i, {{"C_T", 0.1}}, {1.0}, Distribution::kNormal).values[0];
    m += x;
    v += (x - 1.0) * (x - 1.0);
  }
  EXPECT_NEAR(m / n, 1.0, 4 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(v / n), 0.1, 0.003);
}

TEST(Wilson, ClosedFormsAtTheEnds) {
  const double z2 = 1.959963984540054 * 1.959963984540054;
  for (long n : {1L, 10L, 1000L}) {
    const Interval none = wilson95(0, n), all = wilson95(n, n);
    EXPECT_NEAR(none.low, 0.0, 1e-15);
    EXPECT_NEAR(none.high, z2 / (n + z2), 1e-12);
    EXPECT_NEAR(all.low, n / (n + z2), 1e-12);
    EXPECT_NEAR(all.high, 1.0, 1e-15);
    const Interval half = wilson95(n / 2, n);
    if (n % 2 == 0) {
      EXPECT_NEAR(half.low + half.high, 1.0, 1e-12);  // symmetric about 1/2
    }
  }
  // n = 100, k = 50: centre 1/2, half-width z sqrt(1/4 n + z^2/4n^2) / (1 + z^2/n)
  const double n = 100, hw = std::sqrt(z2) * std::sqrt(0.25 / n + z2 / (4 * n * n)) / (1 + z2 / n);
  EXPECT_NEAR(wilson95(50, 100).high, 0.5 + hw, 1e-12);
}

std::vector<std::string> sweepArgs(const std::string& out) {
  return {"sweep",
          "--params",
          kVehicle,
          "--speed",
          "-1",
          "--gains",
          "-0.6566,6.182,10",
          "--vary",
          "PY=-0.8:0.1:3",
          "--vary",
          "Ppsi1=5:7:2",
          "--duration",
          "6",
          "--threads",
          "2",
          "--out",
          out};
}

TEST_F(TempDir, SweepShardsMergeByteIdentical) {
  const std::string whole = path("whole.csv");
  Tool t = tool(sweepArgs(whole));
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.err.find("ETA"), std::string::npos);
  const std::string csv = readFile(whole);
  std::istringstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "PY,Ppsi1,verdict,decay_rate,peak_psi2,jackknife_time,lane_error,lane_overshoot,"
            "stop_reason,t_end,max_re");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0].rfind("-0.8,5,", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("-0.8,7,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[5].rfind("0.1,7,", 0), 0u) << lines[5];
  // P_Y = +0.1 is beyond the static boundary: unstable in theory and in the simulation
  EXPECT_NE(lines[5].find(",unstable,"), std::string::npos) << lines[5];
  const std::string meta = readFile(whole + ".meta.json");
  const sim_core::json::Json m = sim_core::json::parse(meta);
  EXPECT_EQ(m["format"], "trailer_batch/1");
  EXPECT_EQ(m["shard"], (sim_core::json::Json{{"K", 1}, {"N", 1}, {"begin", 0}, {"end", 6}}));
  EXPECT_EQ(m["rows"], 6);
  EXPECT_TRUE(m["git_revision"].is_string());
  EXPECT_EQ(m["parameter_hash"].get<std::string>().size(), 16u);
  ASSERT_EQ(m["definition"]["vary"].size(), 2u);
  EXPECT_EQ(m["definition"]["vary"][0]["name"], "PY");
  EXPECT_EQ(m["definition"]["vary"][0]["from"].get<double>(), -0.8);

  std::vector<std::string> shards;
  for (int k = 1; k <= 4; ++k) {
    const std::string s = path("s" + std::to_string(k) + ".csv");
    auto a = sweepArgs(s);
    a.push_back("--shard");
    a.push_back(std::to_string(k) + "/4");
    Tool ts = tool(a);
    ASSERT_EQ(ts.rc, 0) << ts.err;
    std::istringstream si(readFile(s));
    std::string h;
    std::getline(si, h);
    EXPECT_EQ(h, header);
    shards.push_back(s);
  }
  std::reverse(shards.begin(), shards.end());
  std::swap(shards[0], shards[2]);
  std::vector<std::string> margs = {"merge", "--out", path("merged.csv")};
  margs.insert(margs.end(), shards.begin(), shards.end());
  t = tool(margs);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_EQ(readFile(path("merged.csv")), csv);
  EXPECT_EQ(readFile(path("merged.csv.meta.json")), meta);

  // A missing shard, a duplicate and a shard of another definition: exit 2, nothing written.
  std::vector<std::string> missing = {"merge",   "--out",   path("m2.csv"),
                                      shards[0], shards[1], shards[2]};
  t = tool(missing);
  EXPECT_EQ(t.rc, 2);
  EXPECT_NE(t.err.find("missing"), std::string::npos) << t.err;
  EXPECT_FALSE(std::ifstream(path("m2.csv")).good());
  std::vector<std::string> dup = {"merge",   "--out",   path("m2.csv"), shards[0],
                                  shards[0], shards[1], shards[2],      shards[3]};
  t = tool(dup);
  EXPECT_EQ(t.rc, 2);
  EXPECT_NE(t.err.find("twice"), std::string::npos) << t.err;
  auto other = sweepArgs(path("o.csv"));
  other[6] = "-0.6,6.182,10";
  other.push_back("--shard");
  other.push_back("1/4");
  ASSERT_EQ(tool(other).rc, 0);
  std::vector<std::string> mixed = {"merge", "--out", path("m2.csv"), path("o.csv")};
  for (int k = 2; k <= 4; ++k) mixed.push_back(path("s" + std::to_string(k) + ".csv"));
  t = tool(mixed);
  EXPECT_EQ(t.rc, 2);
  EXPECT_NE(t.err.find("do not belong together"), std::string::npos) << t.err;
  EXPECT_FALSE(std::ifstream(path("m2.csv")).good());
}

std::vector<std::string> mcArgs(const std::string& out) {
  return {"montecarlo",
          "--params",
          kVehicle,
          "--speed",
          "-1",
          "--gains",
          "-0.6566,6.182,10",
          "--runs",
          "8",
          "--seed",
          "123",
          "--perturb",
          "C_F=0.3,m2=0.2",
          "--dist",
          "normal",
          "--duration",
          "4",
          "--out",
          out,
          "--json"};
}

TEST_F(TempDir, MonteCarloRowsDependOnlyOnSeedAndIndex) {
  Tool t = tool(mcArgs(path("mc.csv")));
  ASSERT_EQ(t.rc, 0) << t.err;
  const sim_core::json::Json j = sim_core::json::parse(t.out);
  EXPECT_EQ(j["runs"], 8);
  EXPECT_EQ(j["rows"], 8);
  EXPECT_EQ(j["command"], "montecarlo");
  const double stable = j["stable"].get<double>();
  EXPECT_DOUBLE_EQ(j["p_stable"].get<double>(), stable / 8.0);
  EXPECT_LE(j["ci95_low"].get<double>(), j["p_stable"].get<double>());
  EXPECT_GE(j["ci95_high"].get<double>(), j["p_stable"].get<double>());
  for (const char* f : {"disagreements", "redraws", "early_stops", "steps"})
    EXPECT_TRUE(j[f].is_number_integer()) << f << " in " << t.out;
  const std::string csv = readFile(path("mc.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "run,C_F,m2,verdict,decay_rate,peak_psi2,jackknife_time,lane_error,lane_overshoot,"
            "stop_reason,t_end,max_re,linear_verdict");
  auto a = mcArgs(path("mc3.csv"));
  a.push_back("--shard");
  a.push_back("3/3");
  a.push_back("--threads");
  a.push_back("1");
  ASSERT_EQ(tool(a).rc, 0);
  const std::string part = readFile(path("mc3.csv"));
  const std::string rows = part.substr(part.find('\n') + 1);
  EXPECT_NE(csv.find(rows), std::string::npos);  // rows 5..7, whatever the split and threads
  EXPECT_EQ(rows.rfind("5,", 0), 0u);            // [floor(2 * 8 / 3), 8)
}

TEST_F(TempDir, BadInputExitsTwo) {
  struct Case {
    std::vector<std::string> change;
    std::string needle;
  };
  const std::string out = path("bad.csv");
  auto with = [&](std::vector<std::string> a, const std::vector<std::string>& extra) {
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  auto base = sweepArgs(out);
  auto replaceAt = [&](std::size_t i, const std::string& v) {
    auto a = base;
    a[i] = v;
    return a;
  };
  auto replaceVary = [&](const std::string& v) { return replaceAt(8, v); };
  std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {replaceVary("Ppsi3=0:1:3"), "unknown name 'Ppsi3'"},
      {replaceVary("PY=0:1:0"), "empty range"},
      {with(base, {"--shard", "5/4"}), "K out of range"},
      {with(base, {"--shard", "0/4"}), "K out of range"},
      {with(base, {"--bogus", "1"}), "unknown flag --bogus"},
      {with(base, {"--delay", "2"}), "tau"},
      {replaceVary("speed=-1:1:3"), "V"},
      // 1e12 s ended in std::bad_alloc (exit 1)
      {replaceAt(12, "1e12"), "--duration = '1e12': allowed (0, 86400] s"},
      {replaceAt(12, "0"), "--duration = '0'"},
      // a range for every numeric flag (negative values are values)
      {replaceAt(6, "-0.6566,6.182,1e308"),
       "--gains = '-0.6566,6.182,1e308': Ppsi2 = 1e308 is out of range; allowed [-1000, 1000]"},
      {replaceAt(4, "-1e3"), "--speed = '-1e3': allowed [-100, 100] m/s"},
      {replaceAt(14, "0"), "--threads = '0': allowed a whole number in [1, 256]"},
      {with(base, {"--dt=-0.001"}), "--dt = '-0.001': allowed (0, 1] s"},
      {with(base, {"--duration", "5"}), "flag --duration given twice"},
  };
  auto mc = mcArgs(out);
  mc[12] = "C_X=0.1";
  cases.push_back({mc, "unknown key 'C_X'"});
  for (const auto& c : cases) {
    const Tool t = tool(c.first);
    EXPECT_EQ(t.rc, 2) << c.second << ": " << t.err;
    EXPECT_NE(t.err.find(c.second), std::string::npos) << t.err;
  }
  EXPECT_FALSE(std::ifstream(out).good());
  // submit without sbatch on PATH
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", dir_.c_str(), 1);
  auto sub = std::vector<std::string>{"submit", "--scheduler", "slurm",    "--shards",
                                      "2",      "--out",       path("job")};
  auto job = sweepArgs(out);
  job.pop_back();
  job.pop_back();  // no --out
  sub.insert(sub.end(), job.begin(), job.end());
  const Tool t = tool(sub);
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(t.rc, 2) << t.err;
  EXPECT_NE(t.err.find("sbatch"), std::string::npos) << t.err;
  // --help exits 0 for the tool and each command
  for (const char* c : {"sweep", "montecarlo", "merge", "submit"}) {
    const Tool h = tool({c, "--help"});
    EXPECT_EQ(h.rc, 0) << c;
    EXPECT_NE(h.out.find("usage"), std::string::npos);
  }
  EXPECT_EQ(tool({"--help"}).rc, 0);
  EXPECT_EQ(tool({}).rc, 2);
}

}  // namespace
}  // namespace trailer_control
