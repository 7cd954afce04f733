#include "trailer_control/batch.h"

#include <algorithm>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "delay_stability/parallel_for.h"
#include "trailer_control/git_revision.h"
#include "trailer_model/car_trailer_params.h"

namespace trailer_control {

using sim_core::ParamError;
using sim_core::ParamMap;

// ---- points ----

const std::vector<std::string>& sweepVariableNames() {
  static const std::vector<std::string> names = {"PY",    "Ppsi1",  "Ppsi2", "speed",
                                                 "delay", "filter", "sample"};
  return names;
}

bool isSweepVariable(const std::string& name) {
  const auto& n = sweepVariableNames();
  return std::find(n.begin(), n.end(), name) != n.end();
}

void setVariable(LoopParamMaps& m, const std::string& name, double v) {
  auto set = [](ParamMap& map, const std::string& key, double value) {
    map.numbers[key] = value;
    map.text.erase(key);
  };
  if (name == "PY") {
    set(m.controller, "P_Y", v);
  } else if (name == "Ppsi1") {
    set(m.controller, "P_psi1", v);
  } else if (name == "Ppsi2") {
    set(m.controller, "P_psi2", v);
  } else if (name == "speed") {
    set(m.plant, "V", v);
    set(m.controller, "V", v);
  } else if (name == "delay") {
    set(m.controller, "tau", v);
  } else if (name == "filter") {
    set(m.controller, "T_f", v);
  } else if (name == "sample") {
    set(m.controller, "T_s", v);
  } else {
    std::string list;
    for (const auto& s : sweepVariableNames()) list += (list.empty() ? "" : ", ") + s;
    throw ParamError(name, "unknown variable '" + name + "'; allowed: " + list);
  }
}

long sweepRows(const std::vector<SweepAxis>& axes) {
  long n = 1;
  for (const auto& a : axes) n *= a.axis.n;
  return axes.empty() ? 0 : n;
}

std::vector<double> sweepValues(const std::vector<SweepAxis>& axes, long row) {
  std::vector<double> v(axes.size());
  for (std::size_t j = axes.size(); j-- > 0;) {  // last axis innermost
    const long n = axes[j].axis.n;
    v[j] = axes[j].axis.at(static_cast<int>(row % n));
    row /= n;
  }
  return v;
}

RowRange shardRange(long rows, int K, int N) {
  if (N < 1 || K < 1 || K > N) {
    throw std::invalid_argument("shard " + std::to_string(K) + "/" + std::to_string(N) +
                                " is out of range: K must be in 1.." + std::to_string(N));
  }
  RowRange r;
  r.begin = static_cast<long>((static_cast<long long>(K - 1) * rows) / N);
  r.end = static_cast<long>((static_cast<long long>(K) * rows) / N);
  return r;
}

const char* toString(Distribution d) { return d == Distribution::kUniform ? "uniform" : "normal"; }

bool isVehicleKey(const std::string& key) {
  for (const char* const* k = trailer_model::carTrailerParamKeys(); *k; ++k)
    if (key == *k) return true;
  return false;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

McSample drawSample(std::uint64_t seed, long i, const std::vector<Perturbation>& ps,
                    const std::vector<double>& nominal, Distribution dist) {
  std::mt19937_64 gen(splitmix64(splitmix64(seed) + static_cast<std::uint64_t>(i)));
  auto unit = [&gen] { return static_cast<double>(gen() >> 11) * 0x1.0p-53; };  // [0, 1)
  McSample s;
  s.values.resize(ps.size());
  for (std::size_t j = 0; j < ps.size(); ++j) {
    for (long attempt = 0;; ++attempt) {
      double x;
      if (dist == Distribution::kUniform) {
        x = 2.0 * unit() - 1.0;
      } else {
        const double u1 = 1.0 - unit();  // (0, 1]
        const double u2 = unit();
        x = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
      }
      const double v = nominal[j] * (1.0 + ps[j].rel * x);
      if (v > 0.0 && std::isfinite(v)) {
        s.values[j] = v;
        break;
      }
      ++s.redraws;
      if (attempt > 1000000) {
        throw std::runtime_error("montecarlo: key '" + ps[j].key +
                                 "' stays <= 0 after 1e6 redraws (relative spread too large)");
      }
    }
  }
  return s;
}

Interval wilson95(long k, long n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, z2 = z * z, nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// ---- one run ----

PointResult evaluatePoint(const LoopParamMaps& maps, const EarlyStopOptions& es) {
  const ClosedLoopConfig cfg = closedLoopConfig(maps);
  PointResult r;
  const ControlSettings& s = cfg.controller.settings;
  const TrailerStability lin(cfg.plant.vehicle, cfg.plant.sim.V);
  LoopOptions lo;
  lo.tau = s.tau;
  lo.T_f = s.T_f;
  lo.T_s = s.T_s;
  const delay_stability::Spectrum sp = lin.spectrum({s.P_Y, s.P_psi1, s.P_psi2}, lo, 1);
  r.max_re = sp.max_re;
  r.linear_stable = sp.max_re < 0.0 && sp.unstable == 0;
  ClosedLoop loop(cfg);
  r.metrics = runMetrics(loop, es, sp.converged ? sp.max_re : RunMetrics::kNone);
  return r;
}

// ---- CSV ----

const std::vector<std::string>& metricColumns() {
  static const std::vector<std::string> c = {"verdict",        "decay_rate", "peak_psi2",
                                             "jackknife_time", "lane_error", "lane_overshoot",
                                             "stop_reason",    "t_end",      "max_re"};
  return c;
}

std::string formatNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string metricCells(const PointResult& r) {
  const RunMetrics& m = r.metrics;
  return m.verdict + "," + formatNumber(m.decay_rate) + "," + formatNumber(m.peak_psi2) + "," +
         formatNumber(m.jackknife_time) + "," + formatNumber(m.lane_error) + "," +
         formatNumber(m.lane_overshoot) + "," + toString(m.stop_reason) + "," +
         formatNumber(m.t_end) + "," + formatNumber(r.max_re);
}

// ---- definition ----

long BatchDefinition::rows() const { return command == "sweep" ? sweepRows(axes) : runs; }

std::string BatchDefinition::header() const {
  std::string h;
  if (command == "sweep") {
    for (const auto& a : axes) h += a.name + ",";
  } else {
    h = "run,";
    for (const auto& p : perturbations) h += p.key + ",";
  }
  for (std::size_t i = 0; i < metricColumns().size(); ++i) h += (i ? "," : "") + metricColumns()[i];
  if (command == "montecarlo") h += ",linear_verdict";
  return h;
}

namespace {

using sim_core::json::Json;

std::string exact(double v) {  // round-trip text of a double
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string canonicalMap(const ParamMap& m) {
  std::string s;
  for (const auto& kv : m.numbers) s += kv.first + "=" + exact(kv.second) + "\n";
  for (const auto& kv : m.text) s += kv.first + "='" + kv.second + "'\n";
  return s;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

Json BatchDefinition::definition() const {
  if (command == "sweep") {
    Json vary = Json::array();
    for (const auto& a : axes)
      vary.push_back(
          Json{{"name", a.name}, {"from", a.axis.lo}, {"to", a.axis.hi}, {"n", a.axis.n}});
    return Json{{"vary", vary}};
  }
  Json perturb = Json::array();
  for (const auto& p : perturbations) perturb.push_back(Json{{"key", p.key}, {"rel", p.rel}});
  return Json{{"runs", runs}, {"seed", seed}, {"dist", toString(dist)}, {"perturb", perturb}};
}

namespace {

// The definition's text in the parameter hash: fixed since format trailer_batch/1 (17 digits,
// ", " and ": " between members), so that a hash stays the hash of the same batch; the sidecar's
// "definition" is the JSON of definition().
std::string hashedDefinition(const BatchDefinition& d) {
  std::ostringstream o;
  const auto q = [](const std::string& s) { return sim_core::json::text(Json(s)); };
  if (d.command == "sweep") {
    o << "{" << q("vary") << ": [";
    for (std::size_t i = 0; i < d.axes.size(); ++i)
      o << (i ? ", " : "") << "{" << q("name") << ": " << q(d.axes[i].name) << ", " << q("from")
        << ": " << exact(d.axes[i].axis.lo) << ", " << q("to") << ": " << exact(d.axes[i].axis.hi)
        << ", " << q("n") << ": " << d.axes[i].axis.n << "}";
  } else {
    o << "{" << q("runs") << ": " << d.runs << ", " << q("seed") << ": " << d.seed << ", "
      << q("dist") << ": " << q(toString(d.dist)) << ", " << q("perturb") << ": [";
    for (std::size_t i = 0; i < d.perturbations.size(); ++i)
      o << (i ? ", " : "") << "{" << q("key") << ": " << q(d.perturbations[i].key) << ", "
        << q("rel") << ": " << exact(d.perturbations[i].rel) << "}";
  }
  o << "]}";
  return o.str();
}

}  // namespace

std::string BatchDefinition::parameterHash() const {
  std::string s = "command=" + command + "\n[plant]\n" + canonicalMap(base.plant) +
                  "[controller]\n" + canonicalMap(base.controller) + "[early_stop]\n" +
                  "enabled=" + (early_stop.enabled ? "1" : "0") +
                  "\nsettle_fraction=" + exact(early_stop.settle_fraction) +
                  "\nsettle_dwell=" + exact(early_stop.settle_dwell) +
                  "\ndivergence_factor=" + exact(early_stop.divergence_factor) +
                  "\nfit_spacing=" + exact(early_stop.fit_spacing) +
                  "\nconfirm_fraction=" + exact(early_stop.confirm_fraction) +
                  "\nconfirm_tolerance=" + exact(early_stop.confirm_tolerance) +
                  "\nconfirm_window=" + exact(early_stop.confirm_window) +
                  "\nconfirm_min_window=" + exact(early_stop.confirm_min_window) +
                  "\nconfirm_interval=" + exact(early_stop.confirm_interval) +
                  "\nlinear_bound=" + exact(early_stop.linear_bound) +
                  "\ncommand_bound=" + exact(early_stop.command_bound) + "\n[definition]\n" +
                  hashedDefinition(*this) + "\n";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, fnv1a(s));
  return buf;
}

// ---- rows ----

namespace {

RowResult runRow(const BatchDefinition& def, long row, const std::vector<double>& nominal) {
  RowResult rr;
  LoopParamMaps maps = def.base;
  std::string lead;
  if (def.command == "sweep") {
    const std::vector<double> v = sweepValues(def.axes, row);
    for (std::size_t j = 0; j < v.size(); ++j) {
      setVariable(maps, def.axes[j].name, v[j]);
      lead += formatNumber(v[j]) + ",";
    }
  } else {
    const McSample s = drawSample(def.seed, row, def.perturbations, nominal, def.dist);
    rr.redraws = s.redraws;
    lead = std::to_string(row) + ",";
    for (std::size_t j = 0; j < s.values.size(); ++j) {
      maps.plant.numbers[def.perturbations[j].key] = s.values[j];
      lead += formatNumber(s.values[j]) + ",";
    }
  }
  rr.point = evaluatePoint(maps, def.early_stop);
  rr.line = lead + metricCells(rr.point);
  if (def.command == "montecarlo") rr.line += rr.point.linear_stable ? ",stable" : ",unstable";
  return rr;
}

}  // namespace

std::vector<RowResult> runRows(const BatchDefinition& def, RowRange range, int threads,
                               const BatchProgress& progress) {
  std::vector<double> nominal;
  for (const auto& p : def.perturbations) {
    auto it = def.base.plant.numbers.find(p.key);
    if (it == def.base.plant.numbers.end())
      throw ParamError(p.key, "perturbed key '" + p.key + "' is not in the vehicle file");
    nominal.push_back(it->second);
  }
  const long n = std::max(0L, range.end - range.begin);
  std::vector<RowResult> out(static_cast<std::size_t>(n));
  delay_stability::parallelFor(
      n, threads,
      [&](long i) { out[static_cast<std::size_t>(i)] = runRow(def, range.begin + i, nominal); },
      progress.callback);
  return out;
}

// ---- sidecar ----

namespace {

Json shardJson(int K, int N, RowRange range) {
  return Json{{"K", K}, {"N", N}, {"begin", range.begin}, {"end", range.end}};
}

std::string sidecarText(const Json& meta) { return sim_core::json::text(meta, 2) + "\n"; }

}  // namespace

std::string metaJson(const BatchDefinition& def, int K, int N, RowRange range,
                     const std::string& git_revision) {
  return sidecarText(Json{{"format", "trailer_batch/1"},
                          {"command", def.command},
                          {"definition", def.definition()},
                          {"parameter_hash", def.parameterHash()},
                          {"header", def.header()},
                          {"rows", def.rows()},
                          {"git_revision", git_revision},
                          {"shard", shardJson(K, N, range)}});
}

std::string gitRevision() { return TRAILER_CONTROL_GIT_REVISION; }

// ---- files ----

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write '" + tmp + "'");
    f << text;
    f.close();
    if (!f) throw std::runtime_error("writing '" + tmp + "' failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

// ---- merge ----

namespace {

struct ShardInfo {
  std::string path;
  Json common;  // the sidecar without its shard member
  int K = 0, N = 0;
  long begin = 0, end = 0, rows = 0;
  std::string header;
  std::vector<std::string> lines;  // data lines, each with its newline
};

ShardInfo readShard(const std::string& path) {
  ShardInfo s;
  s.path = path;
  const std::string meta_path = path + ".meta.json";
  std::string meta;
  try {
    meta = readFile(meta_path);
  } catch (const std::exception&) {
    throw std::runtime_error("shard '" + path + "' has no sidecar '" + meta_path +
                             "' (was it written by trailer_batch --shard?)");
  }
  try {
    s.common = sim_core::json::parse(meta, "sidecar '" + meta_path + "'");
    if (!s.common.is_object() || s.common.value("format", "") != "trailer_batch/1")
      throw std::runtime_error("sidecar '" + meta_path + "' is not a trailer_batch/1 sidecar");
    const Json& k = s.common.at("shard");
    s.K = k.at("K").get<int>();
    s.N = k.at("N").get<int>();
    s.begin = k.at("begin").get<long>();
    s.end = k.at("end").get<long>();
    s.common.erase("shard");
    s.rows = s.common.at("rows").get<long>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("sidecar '" + meta_path + "': unreadable shard fields (" + e.what() +
                             ")");
  }
  const std::string csv = readFile(path);
  std::size_t pos = 0;
  bool first = true;
  while (pos < csv.size()) {
    std::size_t nl = csv.find('\n', pos);
    if (nl == std::string::npos)
      throw std::runtime_error("shard '" + path + "' is truncated (last line has no newline)");
    const std::string l = csv.substr(pos, nl + 1 - pos);
    if (first) {
      s.header = l;
      first = false;
    } else {
      s.lines.push_back(l);
    }
    pos = nl + 1;
  }
  if (first) throw std::runtime_error("shard '" + path + "' is empty (no header)");
  if (static_cast<long>(s.lines.size()) != s.end - s.begin) {
    throw std::runtime_error("shard '" + path + "' (K = " + std::to_string(s.K) + ") has " +
                             std::to_string(s.lines.size()) + " rows, its sidecar says " +
                             std::to_string(s.end - s.begin));
  }
  return s;
}

}  // namespace

Merged mergeShards(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::runtime_error("no shard files given");
  std::vector<ShardInfo> shards;
  for (const auto& p : paths) shards.push_back(readShard(p));
  const ShardInfo& ref = shards.front();
  for (const auto& s : shards) {
    if (s.common != ref.common || s.header != ref.header) {
      throw std::runtime_error("shards '" + ref.path + "' and '" + s.path +
                               "' do not belong together (their sidecars differ in the "
                               "definition, parameter hash, header, rows or revision)");
    }
    if (s.N != ref.N) {
      throw std::runtime_error("shards '" + ref.path + "' (N = " + std::to_string(ref.N) +
                               ") and '" + s.path + "' (N = " + std::to_string(s.N) +
                               ") are of different splits");
    }
  }
  const int N = ref.N;
  std::map<int, const ShardInfo*> byK;
  for (const auto& s : shards) {
    if (s.K < 1 || s.K > N)
      throw std::runtime_error("shard '" + s.path + "' has K = " + std::to_string(s.K) +
                               " outside 1.." + std::to_string(N));
    auto it = byK.find(s.K);
    if (it != byK.end())
      throw std::runtime_error("shard " + std::to_string(s.K) + "/" + std::to_string(N) +
                               " given twice: '" + it->second->path + "' and '" + s.path + "'");
    byK[s.K] = &s;
  }
  std::string missing;
  for (int k = 1; k <= N; ++k)
    if (!byK.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw std::runtime_error("shards missing: " + missing + " of 1.." + std::to_string(N));
  const long rows = ref.rows;
  Merged m;
  m.csv = ref.header;
  long expect = 0;
  for (const auto& kv : byK) {
    const ShardInfo& s = *kv.second;
    const RowRange r = shardRange(rows, s.K, N);
    if (s.begin != r.begin || s.end != r.end || s.begin != expect) {
      throw std::runtime_error("shard '" + s.path + "' covers rows " + std::to_string(s.begin) +
                               ".." + std::to_string(s.end) + ", expected " +
                               std::to_string(r.begin) + ".." + std::to_string(r.end));
    }
    expect = s.end;
    for (const auto& l : s.lines) m.csv += l;
    m.rows += static_cast<long>(s.lines.size());
  }
  // The merged sidecar: the common members with the shard K = N = 1 of every row.
  Json meta = ref.common;
  meta["shard"] = shardJson(1, 1, {0, rows});
  m.meta = sidecarText(meta);
  return m;
}

}  // namespace trailer_control
