// trailer_batch command-line tool (see trailer_batch_cli.h).
#include "trailer_control/trailer_batch_cli.h"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "delay_stability/parallel_for.h"
#include "delay_stability/tool_process.h"
#include "sim_core/cli.h"
#include "sim_core/json.h"
#include "trailer_control/control_law.h"
#include "trailer_model/car_trailer_params.h"

namespace trailer_control {

namespace {

using sim_core::ParamError;
using sim_core::Range;
using sim_core::cli::Args;
using sim_core::cli::Command;
using sim_core::cli::UsageError;  // exit status 2
using sim_core::json::Json;
using sim_core::json::number;

const char* kSweepUsage =
    "  trailer_batch sweep --params F --speed V --gains PY,Ppsi1,Ppsi2 --vary NAME=A:B:N\n"
    "                      [--vary NAME=A:B:N ...] [--delay TAU] [--filter T_f] [--sample T_s]\n"
    "                      [--scenario FILE] [--psi2-0 RAD] [--duration S] [--dt H]\n"
    "                      [--threads T] [--shard K/N] [--no-early-stop] --out FILE.csv\n"
    "                      [--png P] [--json]\n";
const char* kMonteCarloUsage =
    "  trailer_batch montecarlo --params F --speed V --gains PY,Ppsi1,Ppsi2 --runs N --seed S\n"
    "                      --perturb KEY=REL[,KEY=REL...] [--dist uniform|normal]\n"
    "                      [... as sweep, without --vary and --png] --out FILE.csv [--json]\n";
const char* kMergeUsage = "  trailer_batch merge --out FILE.csv SHARD.csv...\n";
const char* kSubmitUsage =
    "  trailer_batch submit --scheduler slurm --shards N [--partition P] [--time T] [--wait]\n"
    "                      --out DIR sweep|montecarlo ARGS-without---out\n";
const char* kNotes =
    "NAME: PY, Ppsi1, Ppsi2, speed, delay, filter, sample. KEY: a vehicle key (m1 ... C_T).\n"
    "Every run is the closed loop of sim.launch (plant + controller in lockstep) without ROS;\n"
    "the CSV columns, sidecar, JSON fields and early-stop rules: trailer_control/doc/batch.md.\n";

std::string usage() {
  return std::string("usage:\n") + kSweepUsage + kMonteCarloUsage + kMergeUsage + kSubmitUsage +
         kNotes;
}

const std::vector<std::string> kRunFlags = {"params",  "speed",    "gains",  "delay",    "filter",
                                            "sample",  "scenario", "psi2-0", "duration", "dt",
                                            "threads", "shard",    "out"};

std::vector<std::string> runFlags(std::initializer_list<std::string> more) {
  std::vector<std::string> v = kRunFlags;
  v.insert(v.end(), more);
  return v;
}

int cmdRun(const Args& a, std::ostream& out, std::ostream& err);
int cmdMerge(const Args& a, std::ostream& out, std::ostream& err);
int cmdSubmit(const Args& a, std::ostream& out, std::ostream& err);

const sim_core::cli::Tool& tool() {
  static const sim_core::cli::Tool t = [] {
    sim_core::cli::Tool t;
    t.name = "trailer_batch";
    t.usage = usage();
    Command sweep{"sweep",
                  kSweepUsage,
                  runFlags({"vary", "png"}),
                  {"json", "no-early-stop"},
                  {"params", "speed", "gains", "vary", "out"},
                  cmdRun};
    sweep.repeatable = {"vary"};
    Command mc{"montecarlo",
               kMonteCarloUsage,
               runFlags({"runs", "seed", "perturb", "dist"}),
               {"json", "no-early-stop"},
               {"params", "speed", "gains", "runs", "seed", "perturb", "out"},
               cmdRun};
    Command merge{"merge", kMergeUsage, {"out"}, {"json"}, {"out"}, cmdMerge};
    merge.words = true;
    Command submit{
        "submit",         kSubmitUsage,      {"scheduler", "shards", "partition", "time", "out"},
        {"wait", "json"}, {"shards", "out"}, cmdSubmit};
    submit.rest_after = {"sweep", "montecarlo"};
    t.commands = {sweep, mc, merge, submit};
    return t;
  }();
  return t;
}

const Command& command(const std::string& name) {
  for (const Command& c : tool().commands)
    if (c.name == name) return c;
  throw UsageError("unknown command '" + name + "'");
}

// Longest run of --duration [s]: a day of simulated time (8.64e7 steps at 1 ms, about half a
// minute per run); 1e12 s ran out of memory before the first step.
constexpr double kMaxDuration = 86400.0;

// The allowed ranges of the numeric flags (the controller's own ranges where it has one).
const Range kSpeedRange = Range::closed(-100.0, 100.0);  // --speed [m/s], not 0
const Range kDelayRange = Range::closed(0.0, 60.0);      // --delay [s]
const Range kDtRange = {0.0, 1.0, true, false};          // --dt (0, 1] [s]
const Range kPsi2Range = Range::closed(-M_PI, M_PI);     // --psi2-0 [rad]
const Range kRelRange = Range::closed(0.0, 10.0);        // --perturb KEY=REL

double toNumber(const std::string& flag, const std::string& s, const Range& allowed,
                const std::string& unit = "") {
  return sim_core::cli::checkedNumber(flag, s, allowed, unit);
}

long toWhole(const std::string& flag, const std::string& s, long lo, long hi) {
  return sim_core::cli::checkedWhole(flag, s, lo, hi);
}

std::vector<std::string> split(const std::string& s, char sep) {
  return sim_core::cli::splitList(s, sep);
}

void set(sim_core::ParamMap& m, const std::string& key, double v) {
  m.numbers[key] = v;
  m.text.erase(key);
}

// The base maps (files + fixed flags) and the early-stop options of sweep and montecarlo.
void baseDefinition(const Args& a, BatchDefinition& def) {
  try {
    def.base = loopParamMaps(a.get("params"), a.getOr("scenario", ""));
  } catch (const ParamError& e) {
    throw UsageError(
        std::string(a.has("scenario") ? "flag --params or --scenario: " : "flag --params: ") +
        e.what());
  }
  const double V = a.number("speed", kSpeedRange, "m/s");
  try {
    trailer_model::checkSpeed(V, "speed");
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --speed: ") + e.what());
  }
  setVariable(def.base, "speed", V);
  const std::vector<double> g = a.list("gains", 3, ControlLimits::gain(), "PY,Ppsi1,Ppsi2");
  setVariable(def.base, "PY", g[0]);
  setVariable(def.base, "Ppsi1", g[1]);
  setVariable(def.base, "Ppsi2", g[2]);
  if (a.has("delay")) setVariable(def.base, "delay", a.number("delay", kDelayRange, "s"));
  if (a.has("filter"))
    setVariable(def.base, "filter", a.number("filter", ControlLimits::filter(), "s"));
  if (a.has("sample"))
    setVariable(def.base, "sample", a.number("sample", ControlLimits::period(), "s"));
  if (a.has("dt")) set(def.base.plant, "dt", a.number("dt", kDtRange, "s"));
  // Without a scenario (or a value in it): a 0.01 rad hitch-angle perturbation and 40 s.
  if (a.has("psi2-0")) {
    set(def.base.plant, "initial/psi2", a.number("psi2-0", kPsi2Range, "rad"));
  } else if (!def.base.plant.has("initial/psi2")) {
    set(def.base.plant, "initial/psi2", 0.01);
  }
  if (a.has("duration")) {
    set(def.base.plant, "duration", a.number("duration", {0.0, kMaxDuration, true, false}, "s"));
  } else if (!def.base.plant.has("duration") || !(def.base.plant.numbers.at("duration") > 0.0)) {
    set(def.base.plant, "duration", 40.0);
  }
  def.early_stop.enabled = !a.flag("no-early-stop");
}

// Every row's configuration is checked before anything runs (a bad value of a --vary range or a
// perturbed key is a bad input, exit 2).
void validateRows(const BatchDefinition& def, RowRange r) {
  std::vector<double> nominal;
  for (const auto& p : def.perturbations) nominal.push_back(def.base.plant.numbers.at(p.key));
  for (long row = r.begin; row < r.end; ++row) {
    LoopParamMaps maps = def.base;
    if (def.command == "sweep") {
      const std::vector<double> v = sweepValues(def.axes, row);
      for (std::size_t j = 0; j < v.size(); ++j) setVariable(maps, def.axes[j].name, v[j]);
    } else {
      const McSample s = drawSample(def.seed, row, def.perturbations, nominal, def.dist);
      for (std::size_t j = 0; j < s.values.size(); ++j)
        set(maps.plant, def.perturbations[j].key, s.values[j]);
    }
    try {
      closedLoopConfig(maps);
    } catch (const ParamError& e) {
      throw UsageError("row " + std::to_string(row) + ": bad parameter '" + e.key() +
                       "': " + e.what());
    }
  }
}

// sweep: the --vary axes.
void sweepAxes(const Args& a, BatchDefinition& def) {
  std::set<std::string> seen;
  for (const std::string& v : a.all("vary")) {
    const auto eq = v.find('=');
    if (eq == std::string::npos) throw UsageError("flag --vary = '" + v + "' must be NAME=A:B:N");
    SweepAxis ax;
    ax.name = v.substr(0, eq);
    if (!isSweepVariable(ax.name)) {
      std::string list;
      for (const auto& s : sweepVariableNames()) list += (list.empty() ? "" : ", ") + s;
      throw UsageError("flag --vary: unknown name '" + ax.name + "'; allowed: " + list);
    }
    if (!seen.insert(ax.name).second)
      throw UsageError("flag --vary: '" + ax.name + "' is varied twice");
    const std::string range = v.substr(eq + 1);
    const std::vector<std::string> parts = split(range, ':');
    if (parts.size() == 3 && sim_core::cli::parseNumber(parts[2]).value_or(1.0) < 1)
      throw UsageError("flag --vary " + ax.name + "=" + range +
                       ": empty range (N must be at least 1)");
    try {
      ax.axis = delay_stability::parseAxis(range, "vary " + ax.name);
    } catch (const ParamError& e) {
      throw UsageError(std::string("flag --") + e.what());
    }
    def.axes.push_back(ax);
  }
}

// montecarlo: --runs, --seed, --dist, --perturb.
void monteCarloDefinition(const Args& a, BatchDefinition& def) {
  def.runs = toWhole("runs", a.get("runs"), 1, 100000000);
  const std::string seed = a.get("seed");
  if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos || seed.size() > 20)
    throw UsageError("flag --seed = '" + seed + "' must be a whole number in [0, 2^64)");
  try {
    def.seed = std::stoull(seed);
  } catch (const std::exception&) {
    throw UsageError("flag --seed = '" + seed + "' must be a whole number in [0, 2^64)");
  }
  const std::string dist = a.getOr("dist", "uniform");
  if (dist == "uniform") {
    def.dist = Distribution::kUniform;
  } else if (dist == "normal") {
    def.dist = Distribution::kNormal;
  } else {
    throw UsageError("flag --dist = '" + dist + "'; allowed: uniform, normal");
  }
  std::set<std::string> seen;
  for (const std::string& item : split(a.get("perturb"), ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw UsageError("flag --perturb: '" + item + "' must be KEY=REL");
    Perturbation p;
    p.key = item.substr(0, eq);
    if (!isVehicleKey(p.key)) {
      std::string list;
      for (const char* const* k = trailer_model::carTrailerParamKeys(); *k; ++k)
        list += std::string(list.empty() ? "" : ", ") + *k;
      throw UsageError("flag --perturb: unknown key '" + p.key +
                       "' (not a vehicle key); allowed: " + list);
    }
    if (!seen.insert(p.key).second)
      throw UsageError("flag --perturb: key '" + p.key + "' given twice");
    p.rel = toNumber("perturb", item.substr(eq + 1), kRelRange);
    def.perturbations.push_back(p);
  }
}

BatchRunOptions runOptions(const Args& a) {
  BatchRunOptions o;
  BatchDefinition& def = o.def;
  def.command = a.command;
  if (a.command == "sweep") {
    sweepAxes(a, def);
    if (a.has("png")) o.png = a.get("png");
  } else {
    monteCarloDefinition(a, def);
  }
  baseDefinition(a, def);
  for (const auto& p : def.perturbations)
    if (!def.base.plant.has(p.key))
      throw UsageError("flag --perturb: key '" + p.key + "' is not in the vehicle file");
  o.out = a.get("out");
  o.json = a.flag("json");
  o.threads = a.integer("threads", 1, 256, o.threads);
  if (a.has("shard")) {
    const std::string s = a.get("shard");
    const std::vector<std::string> kn = split(s, '/');
    if (kn.size() != 2) throw UsageError("flag --shard = '" + s + "' must be K/N");
    o.N = static_cast<int>(toWhole("shard", kn[1], 1, 100000));
    o.K = static_cast<int>(toWhole("shard", kn[0], 0, 100000));
    if (o.K < 1 || o.K > o.N)
      throw UsageError("flag --shard = '" + s + "': K out of range, allowed 1.." +
                       std::to_string(o.N));
  }
  validateRows(def, shardRange(def.rows(), o.K, o.N));
  return o;
}

bool onPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  for (const std::string& dir : split(path, ':')) {
    const std::string f = (dir.empty() ? "." : dir) + "/" + exe;
    if (access(f.c_str(), X_OK) == 0) return true;
  }
  return false;
}

// plot_batch.py beside the tool (install space: lib/trailer_control, devel: the relay), or
// TRAILER_BATCH_PLOT.
std::string plotScript() {
  return delay_stability::findToolScript("trailer_control", "plot_batch.py", "TRAILER_BATCH_PLOT");
}

}  // namespace

int batchRun(const BatchRunOptions& o, std::ostream& out, std::ostream& err) {
  const BatchDefinition& def = o.def;
  const RowRange range = shardRange(def.rows(), o.K, o.N);
  const std::string meta = metaJson(def, o.K, o.N, range, gitRevision());
  {  // fail on an unwritable path before the work
    if (access(delay_stability::dirName(o.out).c_str(), W_OK) != 0 ||
        (access(o.out.c_str(), F_OK) == 0 && access(o.out.c_str(), W_OK) != 0))
      throw UsageError("flag --out: cannot write '" + o.out + "'");
  }
  const auto t0 = std::chrono::steady_clock::now();
  delay_stability::ProgressEta progress(
      err,
      def.command +
          (o.N > 1 ? " shard " + std::to_string(o.K) + "/" + std::to_string(o.N) : std::string()),
      "runs");
  BatchProgress bp;
  bp.callback = [&progress](long d, long t) { progress(d, t); };
  const std::vector<RowResult> rows = runRows(def, range, o.threads, bp);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string csv = def.header() + "\n";
  long stable = 0, unstable = 0, jackknife = 0, disagree = 0, redraws = 0, early = 0, steps = 0;
  for (const RowResult& r : rows) {
    csv += r.line + "\n";
    const std::string& v = r.point.metrics.verdict;
    stable += v == "stable";
    unstable += v == "unstable";
    jackknife += v == "jackknife";
    disagree += (v == "stable") != r.point.linear_stable;
    redraws += r.redraws;
    early += r.point.metrics.stop_reason != StopReason::kDuration;
    steps += r.point.metrics.steps;
  }
  writeFileAtomic(o.out, csv);
  writeFileAtomic(o.out + ".meta.json", meta);
  int rc = 0;
  if (!o.png.empty()) {
    std::ostringstream title;
    title << def.command << " " << def.header().substr(0, def.header().find(",verdict"));
    const std::vector<std::string> cmd = {
        "/usr/bin/python3", plotScript(), "--csv", o.out, "--png", o.png};
    if (delay_stability::runProcess(cmd, nullptr) != 0) {
      err << "trailer_batch: plotting failed:";
      for (const auto& c : cmd) err << " " << c;
      err << "\n";
      rc = 1;
    }
  }
  const long n = static_cast<long>(rows.size());
  if (o.json) {
    Json j{{"command", def.command},
           {"rows", n},
           {"total_rows", def.rows()},
           {"shard", std::to_string(o.K) + "/" + std::to_string(o.N)},
           {"stable", stable},
           {"unstable", unstable},
           {"jackknife", jackknife},
           {"disagreements", disagree},
           {"early_stops", early},
           {"steps", steps},
           {"seconds", number(secs)},
           {"threads", o.threads},
           {"out", o.out},
           {"meta", o.out + ".meta.json"},
           {"parameter_hash", def.parameterHash()}};
    if (def.command == "montecarlo") {
      const Interval ci = wilson95(stable, n);
      j["runs"] = n;
      j["p_stable"] = number(n ? double(stable) / n : NAN);
      j["ci95_low"] = number(ci.low);
      j["ci95_high"] = number(ci.high);
      j["redraws"] = redraws;
    }
    out << sim_core::json::text(j) << "\n";
  } else {
    err << def.command << ": " << n << " runs in " << secs << " s (" << stable << " stable, "
        << unstable << " unstable, " << jackknife << " jackknife; " << disagree
        << " disagree with the linear theory) -> " << o.out << "\n";
  }
  return rc;
}

int batchMerge(const MergeOptions& o, std::ostream& out, std::ostream& err) {
  Merged m;
  try {
    m = mergeShards(o.shards);
  } catch (const std::runtime_error& e) {
    err << "trailer_batch merge: " << e.what() << "; nothing written\n";
    return 2;
  }
  writeFileAtomic(o.out, m.csv);
  writeFileAtomic(o.out + ".meta.json", m.meta);
  if (o.json) {
    out << sim_core::json::text(Json{{"rows", m.rows},
                                     {"shards", o.shards.size()},
                                     {"out", o.out},
                                     {"meta", o.out + ".meta.json"}})
        << "\n";
  } else {
    err << "merge: " << o.shards.size() << " shards, " << m.rows << " rows -> " << o.out << "\n";
  }
  return 0;
}

namespace {

std::string shq(const std::string& s) {  // one word for bash
  std::string r = "'";
  for (char c : s) r += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return r + "'";
}

std::string absolute(const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  char buf[4096];
  if (!getcwd(buf, sizeof buf)) throw std::runtime_error("cannot read the working directory");
  return std::string(buf) + "/" + p;
}

std::string cwd() { return absolute("."); }

std::string sbatchHeader(const SubmitOptions& o, const std::string& name, const std::string& log,
                         int cpus) {
  std::string h = "#SBATCH --job-name=" + name + "\n#SBATCH --output=" + log +
                  "\n#SBATCH --chdir=" + cwd() +
                  "\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time_limit.empty()) h += "#SBATCH --time=" + o.time_limit + "\n";
  return h;
}

std::string jobId(const std::string& parsable) {  // "123" or "123;cluster"
  std::string s = parsable.substr(0, parsable.find_first_of(";\n"));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

namespace {

// The submission directory DIR (absolute), created; refused when sbatch is missing or DIR holds
// a submission already.
std::string submissionDir(const SubmitOptions& o) {
  if (!onPath("sbatch")) {
    throw UsageError(
        "submit --scheduler slurm: 'sbatch' is not on PATH; run this on a Slurm login node (or "
        "install the Slurm client, Debian package slurm-client / slurm-wlm)");
  }
  const std::string dir = absolute(o.dir);
  mkdir(dir.c_str(), 0775);
  struct stat st;
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw UsageError("flag --out: cannot create the directory '" + dir + "'");
  if (access((dir + "/shard.sh").c_str(), F_OK) == 0)
    throw UsageError("flag --out: '" + dir +
                     "' already holds a submission (shard.sh); choose a new directory");
  mkdir((dir + "/logs").c_str(), 0775);
  return dir;
}

// The job's command line (quoted words); --threads of the job (default 1 per task) is what each
// array task asks for (`cpus`).
std::string jobLine(const SubmitOptions& o, int& cpus) {
  cpus = 1;
  bool has_threads = false;
  for (std::size_t i = 1; i < o.job_args.size(); ++i) {
    const std::string& a = o.job_args[i];
    if (a == "--threads" && i + 1 < o.job_args.size()) {
      cpus = std::atoi(o.job_args[i + 1].c_str());
      has_threads = true;
    } else if (a.rfind("--threads=", 0) == 0) {
      cpus = std::atoi(a.c_str() + 10);
      has_threads = true;
    }
  }
  cpus = std::max(1, cpus);
  std::string job;
  for (const auto& a : o.job_args) job += " " + shq(a);
  if (!has_threads) job += " --threads " + std::to_string(cpus);
  return job;
}

// shard.sh (one array task), merge.sh and submit.sh (what `trailer_batch submit` does) in dir.
void writeSubmitScripts(const SubmitOptions& o, const std::string& dir) {
  int cpus = 1;
  const std::string job = jobLine(o, cpus);
  const std::string N = std::to_string(o.shards);
  const std::string shard_sh =
      "#!/bin/bash\n"
      "# trailer_batch: one task of the array = shard K of " +
      N +
      " (K = SLURM_ARRAY_TASK_ID).\n"
      "# Written by `trailer_batch submit`; to run it again by hand:\n"
      "#   sbatch --array=1-" +
      N + " " + dir + "/shard.sh\n" +
      sbatchHeader(o, "trailer_batch_shard", dir + "/logs/shard_%a.out", cpus) +
      "set -euo pipefail\n"
      "K=\"${SLURM_ARRAY_TASK_ID:?submit it as an array: sbatch --array=1-" +
      N +
      "}\"\n"
      "exec " +
      shq(o.self) + job + " --shard \"$K/" + N + "\" --out " + shq(dir) + "/shard_\"$K\".csv\n";
  std::string shards;
  for (int k = 1; k <= o.shards; ++k)
    shards += " " + shq(dir + "/shard_" + std::to_string(k) + ".csv");
  const std::string merge_sh =
      "#!/bin/bash\n"
      "# trailer_batch: merges the " +
      N +
      " shards into merged.csv (after the array succeeded).\n"
      "# To run it again by hand:  sbatch --dependency=afterok:ARRAY_JOB_ID " +
      dir + "/merge.sh\n" + sbatchHeader(o, "trailer_batch_merge", dir + "/logs/merge.out", 1) +
      "set -euo pipefail\n"
      "exec " +
      shq(o.self) + " merge --out " + shq(dir + "/merged.csv") + shards + "\n";
  const std::string submit_sh =
      "#!/bin/bash\n"
      "# Submits the array of " +
      N +
      " shards and the merge job that waits for it (what\n"
      "# `trailer_batch submit` did). Outputs: shard_K.csv (+ .meta.json), merged.csv, logs/.\n"
      "set -euo pipefail\n"
      "cd " +
      shq(dir) +
      "\n"
      "array=$(sbatch --parsable --array=1-" +
      N +
      " shard.sh)\n"
      "merge=$(sbatch --parsable --dependency=afterok:\"${array%%;*}\" merge.sh)\n"
      "echo \"array job ${array%%;*}, merge job ${merge%%;*}\"\n";
  writeFileAtomic(dir + "/shard.sh", shard_sh);
  writeFileAtomic(dir + "/merge.sh", merge_sh);
  writeFileAtomic(dir + "/submit.sh", submit_sh);
  for (const char* f : {"/shard.sh", "/merge.sh", "/submit.sh"}) chmod((dir + f).c_str(), 0755);
}

// sbatch ARGS: the job id, or empty (the failure reported on err) when sbatch failed.
std::string sbatch(const std::vector<std::string>& args, const std::string& what,
                   std::ostream& err) {
  std::vector<std::string> cmd = {"sbatch", "--parsable"};
  cmd.insert(cmd.end(), args.begin(), args.end());
  std::string answer;
  const int rc = delay_stability::runProcess(cmd, &answer);
  const std::string id = jobId(answer);
  if (rc != 0 || id.empty()) {
    err << "trailer_batch submit: sbatch of the " << what << " failed (exit " << rc
        << "): " << answer << "\n";
    return "";
  }
  return id;
}

// Waits until the merge job has left the queue; the failure, or empty when merged.csv is there.
std::string waitForMerge(const std::string& dir, const std::string& array_id,
                         const std::string& merge_id, std::ostream& err) {
  const std::string merged_csv = dir + "/merged.csv";
  auto last_note = std::chrono::steady_clock::now();
  for (;;) {
    std::string q;
    const int qrc =
        delay_stability::runProcess({"squeue", "-h", "-j", merge_id, "-o", "%T %r"}, &q);
    if (qrc != 0 || q.find_first_not_of(" \n") == std::string::npos) {  // gone
      if (access(merged_csv.c_str(), R_OK) == 0) return "";
      return "the merge job ended without writing merged.csv (see " + dir + "/logs/merge.out)";
    }
    if (q.find("DependencyNeverSatisfied") != std::string::npos) {
      std::string ignored;
      delay_stability::runProcess({"scancel", merge_id}, &ignored);
      return "a shard of array job " + array_id + " failed, the merge job " + merge_id +
             " can never run and was cancelled (see " + dir + "/logs/shard_*.out)";
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_note > std::chrono::seconds(10)) {
      last_note = now;
      err << "submit: waiting for merge job " << merge_id << ": " << q.substr(0, q.find('\n'))
          << "\n";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

}  // namespace

int batchSubmit(const SubmitOptions& o, std::ostream& out, std::ostream& err) {
  const std::string dir = submissionDir(o);
  writeSubmitScripts(o, dir);
  const std::string N = std::to_string(o.shards);
  const std::string array_id = sbatch({"--array=1-" + N, dir + "/shard.sh"}, "array", err);
  if (array_id.empty()) return 1;
  const std::string merge_id =
      sbatch({"--dependency=afterok:" + array_id, dir + "/merge.sh"}, "merge job", err);
  if (merge_id.empty()) return 1;
  err << "submit: array job " << array_id << " (" << N << " shards), merge job " << merge_id
      << "; outputs in " << dir << "\n";
  if (!o.json) out << "array_job " << array_id << "\nmerge_job " << merge_id << "\n" << std::flush;
  std::string failure;
  if (o.wait) {
    failure = waitForMerge(dir, array_id, merge_id, err);
    if (!failure.empty()) err << "trailer_batch submit: " << failure << "\n";
  }
  if (o.json) {
    Json j{{"scheduler", "slurm"},
           {"array_job", array_id},
           {"merge_job", merge_id},
           {"shards", o.shards},
           {"dir", dir},
           {"merged", dir + "/merged.csv"},
           {"waited", o.wait}};
    if (o.wait) j["ok"] = failure.empty();
    out << sim_core::json::text(j) << "\n";
  }
  return failure.empty() ? 0 : 1;
}

namespace {

int cmdRun(const Args& a, std::ostream& out, std::ostream& err) {
  return batchRun(runOptions(a), out, err);
}

int cmdMerge(const Args& a, std::ostream& out, std::ostream& err) {
  MergeOptions m;
  m.out = a.get("out");
  m.shards = a.words;
  m.json = a.flag("json");
  if (m.shards.empty()) throw UsageError("merge: no shard files given");
  return batchMerge(m, out, err);
}

SubmitOptions submitOptions(const Args& a) {
  SubmitOptions s;
  s.scheduler = a.getOr("scheduler", "slurm");
  if (s.scheduler != "slurm")
    throw UsageError("flag --scheduler = '" + s.scheduler + "'; allowed: slurm");
  s.shards = static_cast<int>(toWhole("shards", a.get("shards"), 1, 100000));
  s.partition = a.getOr("partition", "");
  s.time_limit = a.getOr("time", "");
  for (const std::string* v : {&s.partition, &s.time_limit})
    if (v->find_first_of(" \t\n'\"$`\\") != std::string::npos)
      throw UsageError("flags --partition/--time: '" + *v + "' has a character not allowed");
  s.wait = a.flag("wait");
  s.json = a.flag("json");
  s.dir = a.get("out");
  s.job_args = a.rest;
  s.self = delay_stability::selfPath();
  if (s.job_args.empty())
    throw UsageError("submit: the job's command is missing (sweep or montecarlo, then its flags)");
  for (const auto& j : s.job_args) {
    if (j == "--out" || j.rfind("--out=", 0) == 0 || j == "--shard" ||
        j.rfind("--shard=", 0) == 0 || j == "--png" || j.rfind("--png=", 0) == 0)
      throw UsageError(
          "submit: the job's flags must not hold --out, --shard or --png (submit "
          "sets them); got '" +
          j + "'");
  }
  return s;
}

int cmdSubmit(const Args& a, std::ostream& out, std::ostream& err) {
  const SubmitOptions s = submitOptions(a);
  // The job's flags are checked here, before anything is submitted.
  std::vector<std::string> check(s.job_args.begin() + 1, s.job_args.end());
  check.push_back("--out");
  check.push_back("/dev/null");
  runOptions(sim_core::cli::parse(command(s.job_args[0]), check));
  return batchSubmit(s, out, err);
}

}  // namespace

int runTrailerBatch(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return sim_core::cli::runTool(tool(), argc, argv, out, err);
}

}  // namespace trailer_control
