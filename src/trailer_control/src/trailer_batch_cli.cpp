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

#include "delay_stability/cli.h"
#include "delay_stability/json_writer.h"
#include "delay_stability/parallel_for.h"
#include "delay_stability/tool_process.h"
#include "trailer_model/car_trailer_params.h"

namespace trailer_control {

namespace {

using sim_core::ParamError;

using delay_stability::cli::UsageError;  // exit status 2

const char* kUsage =
    "usage:\n"
    "  trailer_batch sweep --params F --speed V --gains PY,Ppsi1,Ppsi2 --vary NAME=A:B:N\n"
    "                      [--vary NAME=A:B:N ...] [--delay TAU] [--filter T_f] [--sample T_s]\n"
    "                      [--scenario FILE] [--psi2-0 RAD] [--duration S] [--dt H]\n"
    "                      [--threads T] [--shard K/N] [--no-early-stop] --out FILE.csv\n"
    "                      [--png P] [--json]\n"
    "  trailer_batch montecarlo --params F --speed V --gains PY,Ppsi1,Ppsi2 --runs N --seed S\n"
    "                      --perturb KEY=REL[,KEY=REL...] [--dist uniform|normal]\n"
    "                      [... as sweep, without --vary and --png] --out FILE.csv [--json]\n"
    "  trailer_batch merge --out FILE.csv SHARD.csv...\n"
    "  trailer_batch submit --scheduler slurm --shards N [--partition P] [--time T] [--wait]\n"
    "                      --out DIR sweep|montecarlo ARGS-without---out\n"
    "NAME: PY, Ppsi1, Ppsi2, speed, delay, filter, sample. KEY: a vehicle key (m1 ... C_T).\n"
    "Every run is the closed loop of sim.launch (plant + controller in lockstep) without ROS;\n"
    "the CSV columns, sidecar, JSON fields and early-stop rules: trailer_control/doc/batch.md.\n";

struct Args {
  std::string command;
  std::map<std::string, std::vector<std::string>> values;
  std::set<std::string> switches;
  std::vector<std::string> positional;
  std::vector<std::string> rest;  // submit: the job's command and flags

  bool has(const std::string& f) const { return values.count(f) > 0; }
  const std::string& get(const std::string& f) const {
    auto it = values.find(f);
    if (it == values.end()) throw UsageError("missing required flag --" + f);
    return it->second.front();
  }
  std::string getOr(const std::string& f, const std::string& d) const {
    return has(f) ? get(f) : d;
  }
};

const std::set<std::string> kRunFlags = {"params",  "speed",    "gains",  "delay",    "filter",
                                         "sample",  "scenario", "psi2-0", "duration", "dt",
                                         "threads", "shard",    "out"};

struct CommandSpec {
  std::set<std::string> values, switches, repeatable;
  bool positional = false, rest = false;
};

const std::map<std::string, CommandSpec>& specs() {
  static const std::map<std::string, CommandSpec> s = [] {
    std::map<std::string, CommandSpec> m;
    CommandSpec sweep;
    sweep.values = kRunFlags;
    sweep.values.insert({"vary", "png"});
    sweep.switches = {"json", "no-early-stop"};
    sweep.repeatable = {"vary"};
    m["sweep"] = sweep;
    CommandSpec mc;
    mc.values = kRunFlags;
    mc.values.insert({"runs", "seed", "perturb", "dist"});
    mc.switches = {"json", "no-early-stop"};
    m["montecarlo"] = mc;
    CommandSpec merge;
    merge.values = {"out"};
    merge.switches = {"json"};
    merge.positional = true;
    m["merge"] = merge;
    CommandSpec submit;
    submit.values = {"scheduler", "shards", "partition", "time", "out"};
    submit.switches = {"wait", "json"};
    submit.rest = true;
    m["submit"] = submit;
    return m;
  }();
  return s;
}

Args parse(const std::vector<std::string>& argv) {
  Args a;
  if (argv.empty()) throw UsageError("missing command (sweep, montecarlo, merge or submit)");
  a.command = argv[0];
  auto it = specs().find(a.command);
  if (it == specs().end())
    throw UsageError("unknown command '" + a.command +
                     "'; allowed: sweep, montecarlo, merge, submit");
  const CommandSpec& spec = it->second;
  for (std::size_t i = 1; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg.rfind("--", 0) != 0) {
      if (spec.rest && (arg == "sweep" || arg == "montecarlo")) {
        a.rest.assign(argv.begin() + static_cast<long>(i), argv.end());
        break;
      }
      if (spec.positional) {
        a.positional.push_back(arg);
        continue;
      }
      throw UsageError("unexpected argument '" + arg + "' for '" + a.command + "'" +
                       (spec.rest ? " (the job's command is sweep or montecarlo)" : ""));
    }
    std::string name = arg.substr(2), value;
    bool attached = false;
    const auto eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      attached = true;
    }
    if (spec.switches.count(name)) {
      if (attached) throw UsageError("flag --" + name + " takes no value");
      a.switches.insert(name);
      continue;
    }
    if (!spec.values.count(name)) {
      std::string list;
      for (const auto& f : spec.values) list += " --" + f;
      for (const auto& f : spec.switches) list += " --" + f;
      throw UsageError("unknown flag --" + name + " for '" + a.command + "'; allowed:" + list);
    }
    if (!attached) {
      if (i + 1 >= argv.size()) throw UsageError("flag --" + name + " needs a value");
      value = argv[++i];  // may start with '-' (negative numbers)
    }
    if (a.values.count(name) && !spec.repeatable.count(name))
      throw UsageError("flag --" + name + " given twice");
    a.values[name].push_back(value);
  }
  return a;
}

// Longest run of --duration [s]: a day of simulated time (8.64e7 steps at 1 ms, about half a
// minute per run); 1e12 s ran out of memory before the first step.
constexpr double kMaxDuration = 86400.0;

double toNumber(const std::string& flag, const std::string& s) {
  std::size_t pos = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &pos);
  } catch (const std::exception&) {
    pos = 0;
  }
  if (pos == 0 || pos != s.size() || !std::isfinite(v))
    throw UsageError("flag --" + flag + " = '" + s + "' is not a finite number");
  return v;
}

long toWhole(const std::string& flag, const std::string& s, long lo, long hi) {
  const double v = toNumber(flag, s);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    throw UsageError("flag --" + flag + " = '" + s + "' must be a whole number in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<long>(v);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) v.push_back(item);
  if (!s.empty() && s.back() == sep) v.push_back("");
  return v;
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
  const double V = toNumber("speed", a.get("speed"));
  try {
    trailer_model::checkSpeed(V, "speed");
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --speed: ") + e.what());
  }
  setVariable(def.base, "speed", V);
  const std::vector<std::string> g = split(a.get("gains"), ',');
  if (g.size() != 3)
    throw UsageError("flag --gains = '" + a.get("gains") +
                     "' needs 3 comma-separated values (PY,Ppsi1,Ppsi2)");
  setVariable(def.base, "PY", toNumber("gains", g[0]));
  setVariable(def.base, "Ppsi1", toNumber("gains", g[1]));
  setVariable(def.base, "Ppsi2", toNumber("gains", g[2]));
  if (a.has("delay")) setVariable(def.base, "delay", toNumber("delay", a.get("delay")));
  if (a.has("filter")) setVariable(def.base, "filter", toNumber("filter", a.get("filter")));
  if (a.has("sample")) setVariable(def.base, "sample", toNumber("sample", a.get("sample")));
  if (a.has("dt")) set(def.base.plant, "dt", toNumber("dt", a.get("dt")));
  // Without a scenario (or a value in it): a 0.01 rad hitch-angle perturbation and 40 s.
  if (a.has("psi2-0")) {
    set(def.base.plant, "initial/psi2", toNumber("psi2-0", a.get("psi2-0")));
  } else if (!def.base.plant.has("initial/psi2")) {
    set(def.base.plant, "initial/psi2", 0.01);
  }
  if (a.has("duration")) {
    const double d = toNumber("duration", a.get("duration"));
    if (!(d > 0.0 && d <= kMaxDuration))
      throw UsageError("flag --duration = '" + a.get("duration") + "': allowed (0, " +
                       std::to_string(static_cast<long long>(kMaxDuration)) + "] s");
    set(def.base.plant, "duration", d);
  } else if (!def.base.plant.has("duration") || !(def.base.plant.numbers.at("duration") > 0.0)) {
    set(def.base.plant, "duration", 40.0);
  }
  def.early_stop.enabled = !a.switches.count("no-early-stop");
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

BatchRunOptions runOptions(const Args& a) {
  BatchRunOptions o;
  BatchDefinition& def = o.def;
  def.command = a.command;
  if (a.command == "sweep") {
    if (!a.has("vary")) throw UsageError("missing required flag --vary NAME=A:B:N");
    std::set<std::string> seen;
    for (const std::string& v : a.values.at("vary")) {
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
      if (parts.size() == 3 && toNumber("vary", parts[2]) < 1)
        throw UsageError("flag --vary " + ax.name + "=" + range +
                         ": empty range (N must be at least 1)");
      try {
        ax.axis = delay_stability::parseAxis(range, "vary " + ax.name);
      } catch (const ParamError& e) {
        throw UsageError(std::string("flag --") + e.what());
      }
      def.axes.push_back(ax);
    }
    if (a.has("png")) o.png = a.get("png");
  } else {
    def.runs = toWhole("runs", a.get("runs"), 1, 100000000);
    const std::string seed = a.get("seed");
    if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos ||
        seed.size() > 20)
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
      if (eq == std::string::npos)
        throw UsageError("flag --perturb: '" + item + "' must be KEY=REL");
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
      p.rel = toNumber("perturb", item.substr(eq + 1));
      if (!(p.rel >= 0.0) || p.rel > 10.0)
        throw UsageError("flag --perturb: " + item + ": REL must be in [0, 10]");
      def.perturbations.push_back(p);
    }
  }
  baseDefinition(a, def);
  for (const auto& p : def.perturbations)
    if (!def.base.plant.has(p.key))
      throw UsageError("flag --perturb: key '" + p.key + "' is not in the vehicle file");
  o.out = a.get("out");
  o.json = a.switches.count("json") > 0;
  if (a.has("threads")) o.threads = static_cast<int>(toWhole("threads", a.get("threads"), 1, 256));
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

std::string jstr(const std::string& v) { return delay_stability::jsonString(v); }
std::string jnum(double v) { return delay_stability::jsonNumber(v, 15); }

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
    out << "{\"command\": " << jstr(def.command) << ", \"rows\": " << n
        << ", \"total_rows\": " << def.rows()
        << ", \"shard\": " << jstr(std::to_string(o.K) + "/" + std::to_string(o.N))
        << ", \"stable\": " << stable << ", \"unstable\": " << unstable
        << ", \"jackknife\": " << jackknife << ", \"disagreements\": " << disagree
        << ", \"early_stops\": " << early << ", \"steps\": " << steps
        << ", \"seconds\": " << jnum(secs) << ", \"threads\": " << o.threads
        << ", \"out\": " << jstr(o.out) << ", \"meta\": " << jstr(o.out + ".meta.json")
        << ", \"parameter_hash\": " << jstr(def.parameterHash());
    if (def.command == "montecarlo") {
      const Interval ci = wilson95(stable, n);
      out << ", \"runs\": " << n << ", \"p_stable\": " << jnum(n ? double(stable) / n : NAN)
          << ", \"ci95_low\": " << jnum(ci.low) << ", \"ci95_high\": " << jnum(ci.high)
          << ", \"redraws\": " << redraws;
    }
    out << "}\n";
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
    out << "{\"rows\": " << m.rows << ", \"shards\": " << o.shards.size()
        << ", \"out\": " << jstr(o.out) << ", \"meta\": " << jstr(o.out + ".meta.json") << "}\n";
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

int batchSubmit(const SubmitOptions& o, std::ostream& out, std::ostream& err) {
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
  // --threads of the job (default 1 per task) is what each array task asks for.
  int cpus = 1;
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
  const std::string N = std::to_string(o.shards);
  std::string job;
  for (const auto& a : o.job_args) job += " " + shq(a);
  if (!has_threads) job += " --threads " + std::to_string(cpus);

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

  std::string a_out, m_out;
  int rc = delay_stability::runProcess(
      {"sbatch", "--parsable", "--array=1-" + N, dir + "/shard.sh"}, &a_out);
  const std::string array_id = jobId(a_out);
  if (rc != 0 || array_id.empty()) {
    err << "trailer_batch submit: sbatch of the array failed (exit " << rc << "): " << a_out
        << "\n";
    return 1;
  }
  rc = delay_stability::runProcess(
      {"sbatch", "--parsable", "--dependency=afterok:" + array_id, dir + "/merge.sh"}, &m_out);
  const std::string merge_id = jobId(m_out);
  if (rc != 0 || merge_id.empty()) {
    err << "trailer_batch submit: sbatch of the merge job failed (exit " << rc << "): " << m_out
        << "\n";
    return 1;
  }
  err << "submit: array job " << array_id << " (" << N << " shards), merge job " << merge_id
      << "; outputs in " << dir << "\n";
  if (!o.json) out << "array_job " << array_id << "\nmerge_job " << merge_id << "\n" << std::flush;
  bool merged = false;
  std::string failure;
  if (o.wait) {
    const std::string merged_csv = dir + "/merged.csv";
    auto last_note = std::chrono::steady_clock::now();
    for (;;) {
      std::string q;
      const int qrc =
          delay_stability::runProcess({"squeue", "-h", "-j", merge_id, "-o", "%T %r"}, &q);
      const bool gone = qrc != 0 || q.find_first_not_of(" \n") == std::string::npos;
      if (gone) {
        merged = access(merged_csv.c_str(), R_OK) == 0;
        if (!merged)
          failure =
              "the merge job ended without writing merged.csv (see " + dir + "/logs/merge.out)";
        break;
      }
      if (q.find("DependencyNeverSatisfied") != std::string::npos) {
        std::string ignored;
        delay_stability::runProcess({"scancel", merge_id}, &ignored);
        failure = "a shard of array job " + array_id + " failed, the merge job " + merge_id +
                  " can never run and was cancelled (see " + dir + "/logs/shard_*.out)";
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last_note > std::chrono::seconds(10)) {
        last_note = now;
        err << "submit: waiting for merge job " << merge_id << ": " << q.substr(0, q.find('\n'))
            << "\n";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    if (!failure.empty()) err << "trailer_batch submit: " << failure << "\n";
  }
  if (o.json) {
    out << "{\"scheduler\": \"slurm\", \"array_job\": " << jstr(array_id)
        << ", \"merge_job\": " << jstr(merge_id) << ", \"shards\": " << o.shards
        << ", \"dir\": " << jstr(dir) << ", \"merged\": " << jstr(dir + "/merged.csv")
        << ", \"waited\": " << (o.wait ? "true" : "false");
    if (o.wait) out << ", \"ok\": " << (failure.empty() ? "true" : "false");
    out << "}\n";
  }
  return failure.empty() ? 0 : 1;
}

int runTrailerBatch(int argc, char** argv, std::ostream& out, std::ostream& err) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      (args.empty() ? err : out) << kUsage;
      return args.empty() ? 2 : 0;
    }
    // --help of a subcommand (not inside submit's job arguments)
    for (const auto& a : args) {
      if (a == "sweep" || a == "montecarlo") {
        if (args[0] == "submit") break;
      }
      if (a == "--help" || a == "-h") {
        out << kUsage;
        return 0;
      }
    }
    const Args a = parse(args);
    if (a.command == "sweep" || a.command == "montecarlo") return batchRun(runOptions(a), out, err);
    if (a.command == "merge") {
      MergeOptions m;
      m.out = a.get("out");
      m.shards = a.positional;
      m.json = a.switches.count("json") > 0;
      if (m.shards.empty()) throw UsageError("merge: no shard files given");
      return batchMerge(m, out, err);
    }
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
    s.wait = a.switches.count("wait") > 0;
    s.json = a.switches.count("json") > 0;
    s.dir = a.get("out");
    s.job_args = a.rest;
    s.self = delay_stability::selfPath();
    if (s.job_args.empty())
      throw UsageError(
          "submit: the job's command is missing (sweep or montecarlo, then its flags)");
    for (const auto& j : s.job_args) {
      if (j == "--out" || j.rfind("--out=", 0) == 0 || j == "--shard" ||
          j.rfind("--shard=", 0) == 0 || j == "--png" || j.rfind("--png=", 0) == 0)
        throw UsageError(
            "submit: the job's flags must not hold --out, --shard or --png (submit "
            "sets them); got '" +
            j + "'");
    }
    // The job's flags are checked here, before anything is submitted.
    std::vector<std::string> check = s.job_args;
    check.push_back("--out");
    check.push_back("/dev/null");
    runOptions(parse(check));
    return batchSubmit(s, out, err);
  } catch (const UsageError& e) {
    err << "trailer_batch: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const ParamError& e) {
    err << "trailer_batch: bad parameter '" << e.key() << "': " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "trailer_batch: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace trailer_control
