#include "vsc_delay/vsc_stability_cli.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/boundary_io.h"
#include "delay_stability/dde_roots.h"
#include "delay_stability/tool_process.h"
#include "sim_core/param_file.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/d_subdivision.h"
#include "vsc_delay/decay_optimum.h"
#include "vsc_delay/delayed_simulation.h"
#include "vsc_delay/gain_chart.h"
#include "vsc_delay/linear_analysis.h"
#include "vsc_delay/vsc_margin.h"

namespace vsc_delay {

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string opt(const std::optional<double>& v) { return v ? num(*v) : "null"; }
std::string csv(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

const char* kUsage =
    "usage: vsc_stability COMMAND --params FILE --speed U [options]\n"
    "commands: linear, equilibria, roots, zeta-max, chart, dcurves, zeta-curve, phase-plane,\n"
    "          global-map, simulate, delay-margin, margin-chart (see the package README)\n"
    "  vsc_stability delay-margin --params F --speed U [--steer D] [--linear] --gains KV,KR\n"
    "                             [--json]\n"
    "  vsc_stability margin-chart --params F --speed U [--steer D] [--linear] --kv A:B:N\n"
    "                             --kr A:B:N [--levels t1,t2,...] --out m.csv [--png P]\n"
    "                             [--threads T] [--json]\n"
    "--help (-h) prints this.\n";

struct Command {
  std::set<std::string> values, flags, required;
};

const std::map<std::string, Command>& commands() {
  static const std::set<std::string> model = {"params", "speed", "steer", "equilibrium"};
  auto with = [&](std::set<std::string> v) {
    v.insert(model.begin(), model.end());
    return v;
  };
  static const std::map<std::string, Command> c = {
      {"linear", {{"params", "speed"}, {"json"}, {"params", "speed"}}},
      {"equilibria", {with({}), {"json", "linear"}, {"params", "speed", "steer"}}},
      {"roots",
       {with({"gains", "delay", "count"}),
        {"json", "linear"},
        {"params", "speed", "gains", "delay"}}},
      {"zeta-max", {with({"delay"}), {"json", "linear"}, {"params", "speed", "delay"}}},
      {"chart",
       {with({"delay", "kv", "kr", "out", "png", "zeta", "threads"}),
        {"json", "linear"},
        {"params", "speed", "delay", "kv", "kr", "out"}}},
      {"dcurves",
       {with({"delay", "zeta", "kv", "kr", "omega-max", "n", "out"}),
        {"json", "linear"},
        {"params", "speed", "delay", "kv", "kr", "out"}}},
      {"zeta-curve",
       {with({"tau", "out", "png"}), {"json", "linear"}, {"params", "speed", "tau", "out"}}},
      {"phase-plane",
       {with({"gains", "delay", "beta", "yaw", "duration", "dt", "out", "png", "threads"}),
        {"json", "linear"},
        {"params", "speed", "gains", "delay", "out"}}},
      {"global-map",
       {with({"delay", "kv", "kr", "out", "png", "threads"}),
        {"json", "linear"},
        {"params", "speed", "delay", "kv", "kr", "out"}}},
      {"delay-margin", {with({"gains"}), {"json", "linear"}, {"params", "speed", "gains"}}},
      {"margin-chart",
       {with({"kv", "kr", "levels", "out", "png", "threads"}),
        {"json", "linear"},
        {"params", "speed", "kv", "kr", "out"}}},
      {"simulate",
       {with({"gains", "delay", "history", "initial", "duration", "dt", "out", "png"}),
        {"json", "linear"},
        {"params", "speed", "gains", "delay", "out"}}},
  };
  return c;
}

struct Args {
  std::string command;
  std::map<std::string, std::string> v;
  std::set<std::string> f;
  bool has(const std::string& k) const { return v.count(k) > 0; }
  bool flag(const std::string& k) const { return f.count(k) > 0; }
};

std::string join(const std::set<std::string>& s) {
  std::string o;
  for (const auto& x : s) o += (o.empty() ? "--" : ", --") + x;
  return o;
}

Args parse(int argc, char** argv) {
  if (argc < 2) throw UsageError(std::string("missing command\n") + kUsage);
  Args a;
  a.command = argv[1];
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      a.command = "help";
      return a;
    }
  const auto it = commands().find(a.command);
  if (it == commands().end()) throw UsageError("unknown command '" + a.command + "'\n" + kUsage);
  const Command& c = it->second;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0)
      throw UsageError("unexpected argument '" + s + "' (flags start with --)");
    s = s.substr(2);
    std::string val;
    bool has_val = false;
    const auto eq = s.find('=');
    if (eq != std::string::npos) {
      val = s.substr(eq + 1);
      s = s.substr(0, eq);
      has_val = true;
    }
    if (c.flags.count(s)) {
      if (has_val) throw UsageError("--" + s + " takes no value");
      a.f.insert(s);
    } else if (c.values.count(s)) {
      if (!has_val) {
        if (i + 1 >= argc) throw UsageError("--" + s + " needs a value");
        val = argv[++i];  // may start with '-'
      }
      if (a.v.count(s)) throw UsageError("--" + s + " given twice");
      a.v[s] = val;
    } else {
      throw UsageError("unknown flag --" + s + " for '" + a.command +
                       "'; allowed: " + join(c.values) + ", " + join(c.flags));
    }
  }
  for (const auto& r : c.required)
    if (!a.has(r)) throw UsageError("'" + a.command + "' needs --" + r);
  return a;
}

double number(const Args& a, const std::string& k, const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(x))
    throw UsageError("--" + k + ": '" + text + "' is not a finite number");
  (void)a;
  return x;
}
double number(const Args& a, const std::string& k) { return number(a, k, a.v.at(k)); }
double number(const Args& a, const std::string& k, double fallback, double lo, double hi,
              const std::string& allowed) {
  const double x = a.has(k) ? number(a, k) : fallback;
  if (!(x >= lo && x <= hi))
    throw UsageError("--" + k + " = " + num(x) + " is out of range; allowed: " + allowed);
  return x;
}
int integer(const Args& /*a*/, const std::string& k, const std::string& t, int lo, int hi) {
  char* end = nullptr;
  const long x = std::strtol(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || x < lo || x > hi)
    throw UsageError("--" + k + ": '" + t + "' is not an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return static_cast<int>(x);
}
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> o;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      o.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  o.push_back(cur);
  return o;
}
std::vector<double> list(const Args& a, const std::string& k, std::size_t n) {
  const auto parts = split(a.v.at(k), ',');
  if (n && parts.size() != n)
    throw UsageError("--" + k + ": expected " + std::to_string(n) +
                     " comma-separated numbers, got '" + a.v.at(k) + "'");
  std::vector<double> o;
  for (const auto& p : parts) o.push_back(number(a, k, p));
  return o;
}
GridSpec grid(const Args& a, const std::string& k, bool need_n, int max_n = 2000) {
  const auto parts = split(a.v.at(k), ':');
  if (parts.size() != (need_n ? 3u : 2u) && !(need_n == false && parts.size() == 3u))
    throw UsageError("--" + k + ": expected " + std::string(need_n ? "A:B:N" : "A:B") + ", got '" +
                     a.v.at(k) + "'");
  GridSpec g;
  g.lo = number(a, k, parts[0]);
  g.hi = number(a, k, parts[1]);
  g.n = parts.size() == 3 ? integer(a, k, parts[2], 1, max_n) : 2;
  if (g.n > 1 && !(g.hi > g.lo)) throw UsageError("--" + k + ": B must be larger than A");
  return g;
}

struct Setup {
  VscParams p;
  double u = 0.0, delta = 0.0;
  bool linear = false;
  PlantMatrix M;
  Equilibrium eq;
  std::vector<Equilibrium> all;
  std::unique_ptr<BicycleModel> model;
};

Setup setup(const Args& a, bool need_model = true) {
  Setup s;
  s.p = VscParams::fromParams(sim_core::loadParamFile(a.v.at("params")));
  s.u = checkSpeed(number(a, "speed"));
  s.delta = a.has("steer") ? checkSteering(number(a, "steer")) : 0.0;
  s.linear = a.flag("linear") || a.command == "linear";
  if (!need_model) return s;
  if (s.linear) {
    s.M = linearMatrix(s.p, s.u);
    const Eigen::Vector2d x0 = linearEquilibrium(s.p, s.u, s.delta);
    s.eq.v = x0[0];
    s.eq.r = x0[1];
    s.eq.beta = std::atan(x0[0] / s.u);
    s.eq.J = s.M.A;
    s.eq.b0 = s.M.b0();
    s.eq.c0 = s.M.c0();
    s.eq.type = classifyEquilibrium(s.M.A);
    s.all = {s.eq};
    s.model = std::make_unique<BicycleModel>(s.p, TyreKind::kLinear);
  } else {
    s.model = std::make_unique<BicycleModel>(s.p, TyreKind::kPac2002);
    s.all = EquilibriumFinder(*s.model, s.delta, s.u).find();
    if (s.all.empty()) throw std::runtime_error("no equilibrium for these inputs");
    if (a.has("equilibrium")) {
      const int i =
          integer(a, "equilibrium", a.v.at("equilibrium"), 0, static_cast<int>(s.all.size()) - 1);
      s.eq = s.all[i];
    } else {
      s.eq = principalEquilibrium(s.all);
    }
    s.M.A = s.eq.J;
  }
  return s;
}

double delayArg(const Args& a) { return number(a, "delay", 0.0, 0.0, 60.0, "[0, 60] s"); }

class ProgressBar {
 public:
  ProgressBar(std::ostream& err, std::string what)
      : err_(err), what_(std::move(what)), t0_(std::chrono::steady_clock::now()) {}
  void operator()(long done, long total) {
    const double f = total > 0 ? static_cast<double>(done) / total : 1.0;
    if (f < next_ && done < total) return;
    next_ = f + 0.1;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = f > 0 ? el * (1.0 - f) / f : 0.0;
    char b[160];
    std::snprintf(b, sizeof b, "%s: %3.0f%% (%ld/%ld), elapsed %.1f s, ETA %.1f s\n", what_.c_str(),
                  100.0 * f, done, total, el, eta);
    err_ << b << std::flush;
  }

 private:
  std::ostream& err_;
  std::string what_;
  std::chrono::steady_clock::time_point t0_;
  double next_ = 0.0;
};

std::ofstream openOut(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw UsageError("--out: cannot write '" + path + "'");
  return f;
}

std::string sidecar(const std::string& out, const std::string& suffix) {
  const auto dot = out.rfind(".csv");
  return (dot != std::string::npos && dot + 4 == out.size() ? out.substr(0, dot) : out) + suffix;
}

int plot(const std::string& kind, const std::string& csvfile, const std::string& png,
         std::ostream& err) {
  std::string script;
  try {
    script = delay_stability::findToolScript("vsc_delay", "plot_vsc.py", "VSC_STABILITY_PLOT");
  } catch (const std::runtime_error& e) {
    err << "vsc_stability: " << e.what() << "\n";
    return 1;
  }
  if (delay_stability::runPython(script, {kind, csvfile, png}) != 0) {
    err << "vsc_stability: the plot script failed (" << script << " " << kind << " " << csvfile
        << " " << png << ")\n";
    return 1;
  }
  err << "vsc_stability: wrote " << png << "\n";
  return 0;
}

void writeDcurves(std::ostream& f, const PlantMatrix& M, double tau,
                  const std::vector<double>& zetas, const GridSpec& kv, const GridSpec& kr,
                  double wmax, int n) {
  f << "zeta,kind,omega,kv,kr\n";
  for (double z : zetas) {
    const StaticLine s = staticLine(M, tau, z);
    for (const auto& k : s.sample(kv.lo, kv.hi, kr.lo, kr.hi, 200))
      f << csv(z) << ",static,0," << csv(k[0]) << "," << csv(k[1]) << "\n";
    const DCurve c = dCurve(M, tau, z, wmax, n);
    for (std::size_t i = 0; i < c.omega.size(); ++i)
      f << csv(z) << ",dynamic," << csv(c.omega[i]) << "," << csv(c.k[i][0]) << ","
        << csv(c.k[i][1]) << "\n";
  }
}

std::string eqJson(const Equilibrium& e) {
  return "{\"v\": " + num(e.v) + ", \"r\": " + num(e.r) + ", \"beta\": " + num(e.beta) +
         ", \"b0\": " + num(e.b0) + ", \"c0\": " + num(e.c0) + ", \"type\": \"" + e.type +
         "\", \"alpha_f\": " + num(e.alpha_f) + ", \"alpha_r\": " + num(e.alpha_r) + "}";
}

int cmdDelayMargin(const Args& a, const Setup& s, std::ostream& out) {
  const auto g = list(a, "gains", 2);
  const delay_stability::DelayMarginResult r = vscDelayMargin(s.M, g[0], g[1]);
  if (a.flag("json")) {
    out << "{\"tau_margin\": " << num(r.tau_margin) << ", \"omega\": " << num(r.omega)
        << ", \"method\": \"" << r.method << "\", \"crossing_omegas\": [";
    for (std::size_t i = 0; i < r.crossing_omegas.size(); ++i)
      out << (i ? ", " : "") << num(r.crossing_omegas[i]);
    out << "], \"max_re_0\": " << num(r.max_re_0)
        << ", \"stable_without_delay\": " << (r.max_re_0 < 0 ? "true" : "false")
        << ", \"kv\": " << num(g[0]) << ", \"kr\": " << num(g[1]) << ", \"model\": \""
        << (s.linear ? "linear" : "pac2002") << "\", \"v0\": " << num(s.eq.v)
        << ", \"r0\": " << num(s.eq.r) << "}\n";
  } else if (r.tau_margin == 0.0) {
    out << "unstable without delay (max_re " << r.max_re_0 << ")\n";
  } else if (std::isinf(r.tau_margin)) {
    out << "stable for every delay\n";
  } else {
    out << "tau_margin " << r.tau_margin << " s at omega " << r.omega << " rad/s (" << r.method
        << ")\n";
  }
  return 0;
}

int cmdMarginChart(const Args& a, const Setup& s, std::ostream& out, std::ostream& err) {
  const GridSpec kv = grid(a, "kv", true), kr = grid(a, "kr", true);
  std::vector<double> levels;
  if (a.has("levels"))
    for (double l : list(a, "levels", 0)) {
      if (!(l > 0.0) || l > 60.0)
        throw UsageError("--levels: " + num(l) + " is not a delay in (0, 60] s");
      levels.push_back(l);
    }
  const int threads = a.has("threads") ? integer(a, "threads", a.v.at("threads"), 1, 64) : 2;
  std::vector<double> xs, ys;
  for (int i = 0; i < kv.n; ++i) xs.push_back(kv.at(i));
  for (int j = 0; j < kr.n; ++j) ys.push_back(kr.at(j));
  ProgressBar pb(err, "margin-chart");
  const auto t0 = std::chrono::steady_clock::now();
  const delay_stability::MarginMap map(vscAffineLoop(s.M));
  const auto pts = map.grid(xs, ys, threads, std::ref(pb));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    delay_stability::writeMarginCsv(a.v.at("out"), pts, "kv", "kr");
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--out: ") + e.what());
  }
  if (a.flag("json"))
    out << "{" << delay_stability::marginJson(pts, levels) << ", \"seconds\": " << num(secs)
        << ", \"threads\": " << threads << ", \"out\": \"" << a.v.at("out") << "\"}\n";
  if (!a.has("png")) return 0;
  std::string lv;
  for (double l : levels) lv += (lv.empty() ? "" : ",") + num(l);
  const std::string title = "delay margin: u = " + num(s.u) + " m/s, delta = " + num(s.delta) +
                            " rad, " + (s.linear ? "linear" : "PAC2002 Jacobian");
  std::vector<std::string> args = {"--csv",       a.v.at("out"), "--png",
                                   a.v.at("png"), "--title",     title};
  if (!lv.empty()) args.insert(args.end(), {"--levels", lv});
  try {
    const std::string script =
        delay_stability::findToolScript("delay_stability", "plot_margin.py", "TRAILER_MARGIN_PLOT");
    if (delay_stability::runPython(script, args) != 0) {
      err << "vsc_stability: the plot script failed (" << script << ")\n";
      return 1;
    }
  } catch (const std::runtime_error& e) {
    err << "vsc_stability: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int run(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const std::string& c = a.command;
  if (c == "linear") {
    Setup s = setup(a, false);
    const PlantMatrix M = linearMatrix(s.p, s.u);
    const auto ucr = criticalSpeed(s.p);
    const auto tcr = criticalDelay(M.b0(), M.c0());
    const auto ts = tauStar(M.b0(), M.c0());
    if (json) {
      out << "{\"a11\": " << num(M.A(0, 0)) << ", \"a12\": " << num(M.A(0, 1))
          << ", \"a21\": " << num(M.A(1, 0)) << ", \"a22\": " << num(M.A(1, 1))
          << ", \"b0\": " << num(M.b0()) << ", \"c0\": " << num(M.c0())
          << ", \"u_cr\": " << opt(ucr) << ", \"tau_cr\": " << opt(tcr)
          << ", \"tau_star\": " << opt(ts)
          << ", \"understeer_moment\": " << num(s.p.understeerMoment())
          << ", \"characteristic\": \"" << (s.p.understeerMoment() > 0 ? "oversteer" : "understeer")
          << "\"}\n";
    } else {
      out << "A (13) = [" << M.A(0, 0) << " " << M.A(0, 1) << "; " << M.A(1, 0) << " " << M.A(1, 1)
          << "]\n"
          << "b0 = " << M.b0() << ", c0 = " << M.c0()
          << "\nC_f a - C_r b = " << s.p.understeerMoment() << " N m\nu_cr = " << opt(ucr)
          << " m/s, tau_cr = " << opt(tcr) << " s, tau_star = " << opt(ts) << " s\n";
    }
    return 0;
  }
  Setup s = setup(a);
  if (c == "equilibria") {
    if (json) {
      out << "{\"equilibria\": [";
      for (std::size_t i = 0; i < s.all.size(); ++i) out << (i ? ", " : "") << eqJson(s.all[i]);
      int pi = 0;
      for (std::size_t i = 0; i < s.all.size(); ++i)
        if (s.all[i].v == s.eq.v && s.all[i].r == s.eq.r) pi = static_cast<int>(i);
      out << "], \"principal\": " << pi << ", \"model\": \"" << (s.linear ? "linear" : "pac2002")
          << "\"}\n";
    } else {
      for (const auto& e : s.all)
        out << "v = " << e.v << " m/s, r = " << e.r << " rad/s, beta = " << e.beta
            << " rad: " << e.type << "\n";
    }
    return 0;
  }
  if (c == "delay-margin") return cmdDelayMargin(a, s, out);
  if (c == "margin-chart") return cmdMarginChart(a, s, out, err);
  const double tau = delayArg(a);
  if (c == "roots") {
    const auto g = list(a, "gains", 2);
    delay_stability::RootOptions o;
    o.count = a.has("count") ? integer(a, "count", a.v.at("count"), 1, 100) : 6;
    const auto sys = rankOne(s.M, g[0], g[1], tau);
    const auto res = delay_stability::rightmostRoots(sys, o);
    const int stepan = stepanCount(s.M, g[0], g[1], tau);
    const int spectral = delay_stability::unstableRootCount(sys);
    if (json) {
      out << "{\"roots\": [";
      for (std::size_t i = 0; i < res.roots.size(); ++i)
        out << (i ? ", " : "") << "{\"re\": " << num(res.roots[i].real())
            << ", \"im\": " << num(res.roots[i].imag()) << "}";
      out << "], \"max_re\": " << num(res.max_re)
          << ", \"stable\": " << (res.max_re < 0 ? "true" : "false")
          << ", \"unstable_roots\": " << spectral
          << ", \"stepan_count\": " << (stepan < 0 ? "null" : std::to_string(stepan))
          << ", \"converged\": " << (res.converged ? "true" : "false")
          << ", \"v0\": " << num(s.eq.v) << ", \"r0\": " << num(s.eq.r) << "}\n";
    } else {
      for (const auto& z : res.roots)
        out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i\n";
      out << "max_re = " << res.max_re << (res.max_re < 0 ? " (stable)" : " (unstable)")
          << ", unstable roots " << spectral << ", Stepan's count " << stepan << "\n";
    }
    return 0;
  }
  if (c == "zeta-max") {
    if (!(tau > 0.0))
      throw UsageError("--delay must be > 0 for zeta-max (no delay: unbounded decay rate)");
    const DecayOptimum o = optimiseDecay(s.M, tau);
    if (json) {
      out << "{\"zeta_max\": " << num(o.zeta) << ", \"kv\": " << num(o.kv)
          << ", \"kr\": " << num(o.kr) << ", \"formula\": " << opt(o.formula41)
          << ", \"formula_44\": " << opt(o.formula44) << ", \"tau_star\": " << opt(o.tau_star)
          << ", \"method\": \"" << o.method << "\", \"omega\": " << num(o.omega)
          << ", \"engine_max_re\": " << num(o.engine_max_re) << ", \"v0\": " << num(s.eq.v)
          << ", \"r0\": " << num(s.eq.r) << "}\n";
    } else {
      out << "zeta_max = " << o.zeta << " 1/s at k_v = " << o.kv << ", k_r = " << o.kr << " ("
          << o.method << ")\neq. (41): " << opt(o.formula41) << ", eq. (44): " << opt(o.formula44)
          << ", tau_star = " << opt(o.tau_star) << "\n";
    }
    return 0;
  }
  const int threads = a.has("threads") ? integer(a, "threads", a.v.at("threads"), 1, 64) : 2;
  if (c == "chart") {
    const GridSpec kv = grid(a, "kv", true), kr = grid(a, "kr", true);
    ProgressBar pb(err, "chart");
    ChartStats st;
    const auto pts = computeChart(s.M, tau, kv, kr, threads, std::ref(pb), &st);
    auto f = openOut(a.v.at("out"));
    f << "kv,kr,max_re,unstable_roots\n";
    for (const auto& p : pts)
      f << csv(p.kv) << "," << csv(p.kr) << "," << csv(p.max_re) << "," << p.unstable << "\n";
    f.close();
    std::vector<double> zetas = {0.0};
    if (a.has("zeta"))
      for (double z : list(a, "zeta", 0)) zetas.push_back(z);
    const std::string dc = sidecar(a.v.at("out"), "_dcurves.csv");
    {
      auto g = openOut(dc);
      writeDcurves(g, s.M, tau, zetas, kv, kr, tau > 0 ? 4.0 * M_PI / tau : 100.0, 4000);
    }
    err << "chart: " << st.points << " points, " << st.engine_calls << " engine solves\n";
    if (json)
      out << "{\"points\": " << st.points << ", \"engine_calls\": " << st.engine_calls
          << ", \"dcurves\": \"" << dc << "\"}\n";
    if (a.has("png")) return plot("chart", a.v.at("out"), a.v.at("png"), err);
    return 0;
  }
  if (c == "dcurves") {
    const GridSpec kv = grid(a, "kv", false), kr = grid(a, "kr", false);
    std::vector<double> zetas = a.has("zeta") ? list(a, "zeta", 0) : std::vector<double>{0.0};
    const double wmax =
        number(a, "omega-max", tau > 0 ? 4.0 * M_PI / tau : 100.0, 1e-6, 1e6, "(0, 1e6]");
    const int n = a.has("n") ? integer(a, "n", a.v.at("n"), 2, 1000000) : 4000;
    auto f = openOut(a.v.at("out"));
    writeDcurves(f, s.M, tau, zetas, kv, kr, wmax, n);
    if (json) out << "{\"out\": \"" << a.v.at("out") << "\"}\n";
    return 0;
  }
  if (c == "zeta-curve") {
    const GridSpec tg = grid(a, "tau", true, 500);
    if (!(tg.lo > 0.0)) throw UsageError("--tau: delays must be > 0");
    const auto ts = tauStar(s.M.b0(), s.M.c0());
    const auto tb = tauBar(s.M.b0(), s.M.c0());
    ProgressBar pb(err, "zeta-curve");
    auto f = openOut(a.v.at("out"));
    f << "tau,zeta_41,zeta_44,zeta_num,kv,kr,method\n";
    for (int i = 0; i < tg.n; ++i) {
      const double t = tg.at(i);
      const DecayOptimum o = optimiseDecay(s.M, t);
      f << csv(t) << "," << (o.formula41 ? csv(*o.formula41) : "nan") << ","
        << (o.formula44 ? csv(*o.formula44) : "nan") << "," << csv(o.zeta) << "," << csv(o.kv)
        << "," << csv(o.kr) << "," << o.method << "\n";
      pb(i + 1, tg.n);
    }
    f.close();
    {
      auto m = openOut(sidecar(a.v.at("out"), "_marks.csv"));
      m << "name,tau,zeta\n";
      if (ts) m << "tau_star," << csv(*ts) << ",nan\n";
      if (tb)
        m << "tau_bar," << csv(*tb) << "," << csv(*zetaMaxTripleRoot(s.M.b0(), s.M.c0(), *tb))
          << "\n";
    }
    if (json)
      out << "{\"tau_star\": " << opt(ts) << ", \"tau_bar\": " << opt(tb)
          << ", \"b0\": " << num(s.M.b0()) << ", \"c0\": " << num(s.M.c0()) << "}\n";
    else
      out << "tau_star = " << opt(ts) << " s, tau_bar = " << opt(tb) << " s\n";
    if (a.has("png")) return plot("zeta-curve", a.v.at("out"), a.v.at("png"), err);
    return 0;
  }
  const auto need_gains = [&]() { return list(a, "gains", 2); };
  LoopSetup ls;
  ls.delta = s.delta;
  ls.u = s.u;
  ls.tau = tau;
  ls.v0 = s.eq.v;
  ls.r0 = s.eq.r;
  SimOptions so;
  so.duration = number(a, "duration", 10.0, 1e-3, 1e4, "(0, 1e4] s");
  so.dt_max = number(a, "dt", 0.005, 1e-5, 0.1, "[1e-5, 0.1] s");
  if (c == "phase-plane") {
    const auto g = need_gains();
    ls.kv = g[0];
    ls.kr = g[1];
    GridSpec gb{-0.3, 0.3, 20}, gy{s.eq.r - 0.8, s.eq.r + 0.8, 20};
    if (a.has("beta")) gb = grid(a, "beta", true, 200);
    if (a.has("yaw")) gy = grid(a, "yaw", true, 200);
    if (gb.lo <= -1.5 || gb.hi >= 1.5) throw UsageError("--beta: allowed within (-1.5, 1.5) rad");
    std::vector<Eigen::Vector2d> starts;
    for (int i = 0; i < gb.n; ++i)
      for (int j = 0; j < gy.n; ++j) starts.emplace_back(gb.at(i), gy.at(j));
    so.sample_every = std::max(1, static_cast<int>(0.02 / so.dt_max));
    err << "phase-plane: " << starts.size() << " trajectories of " << so.duration << " s\n";
    const auto trs = phasePlane(*s.model, ls, starts, so, threads);
    auto f = openOut(a.v.at("out"));
    f << "id,t,beta,r\n";
    for (std::size_t i = 0; i < trs.size(); ++i)
      for (std::size_t k = 0; k < trs[i].t.size(); ++k)
        f << i << "," << csv(trs[i].t[k]) << "," << csv(std::atan(trs[i].x[k][0] / s.u)) << ","
          << csv(trs[i].x[k][1]) << "\n";
    f.close();
    const auto eqs = EquilibriumFinder(*s.model, s.delta, s.u).find(ls.kv, ls.kr, ls.v0, ls.r0);
    auto e = openOut(sidecar(a.v.at("out"), "_equilibria.csv"));
    e << "beta,r,v,type,max_re_delayed,desired\n";
    for (const auto& q : eqs) {
      PlantMatrix Mq;  // open-loop Jacobian at q; the feedback acts with the delay
      Mq.A = q.J;
      Mq.A(1, 0) -= ls.kv;
      Mq.A(1, 1) += ls.kr;
      const double mre = delay_stability::rightmostRoots(rankOne(Mq, ls.kv, ls.kr, tau)).max_re;
      const bool desired = std::abs(q.v - s.eq.v) < 1e-6 && std::abs(q.r - s.eq.r) < 1e-6;
      e << csv(q.beta) << "," << csv(q.r) << "," << csv(q.v) << "," << q.type << "," << csv(mre)
        << "," << desired << "\n";
    }
    e.close();
    auto m = openOut(sidecar(a.v.at("out"), "_meta.csv"));
    m << "key,value\nu," << csv(s.u) << "\ndelta," << csv(s.delta) << "\nkv," << csv(ls.kv)
      << "\nkr," << csv(ls.kr) << "\ntau," << csv(tau) << "\nr_steady_max,"
      << csv(std::min(s.p.mu_f, s.p.mu_r) * s.p.g / s.u) << "\n";
    m.close();
    int diverged = 0;
    for (const auto& t : trs) diverged += t.diverged;
    if (json)
      out << "{\"trajectories\": " << trs.size() << ", \"diverged\": " << diverged
          << ", \"equilibria\": " << eqs.size() << "}\n";
    if (a.has("png")) return plot("phase-plane", a.v.at("out"), a.v.at("png"), err);
    return 0;
  }
  if (c == "global-map") {
    if (s.linear) throw UsageError("--linear: global-map needs the non-linear (PAC2002) model");
    const GridSpec kv = grid(a, "kv", true, 1000), kr = grid(a, "kr", true, 1000);
    ProgressBar pb(err, "global-map");
    const auto pts =
        computeGlobalMap(*s.model, s.delta, s.u, s.eq, tau, kv, kr, threads, std::ref(pb));
    auto f = openOut(a.v.at("out"));
    f << "kv,kr,max_re,unstable_roots,equilibria,saddles,beta_u,epsilon,class\n";
    for (const auto& p : pts)
      f << csv(p.kv) << "," << csv(p.kr) << "," << csv(p.max_re) << "," << p.unstable << ","
        << p.equilibria << "," << p.saddles << "," << csv(p.beta_u) << "," << csv(p.epsilon) << ","
        << p.cls << "\n";
    f.close();
    if (json) {
      int n1 = 0;
      for (const auto& p : pts) n1 += p.cls == 1;
      out << "{\"points\": " << pts.size() << ", \"globally_stable\": " << n1 << "}\n";
    }
    if (a.has("png")) return plot("global-map", a.v.at("out"), a.v.at("png"), err);
    return 0;
  }
  if (c == "simulate") {
    const auto g = need_gains();
    ls.kv = g[0];
    ls.kr = g[1];
    Eigen::Vector2d hist(s.eq.v, s.eq.r), x0 = hist;
    if (a.has("history")) {
      const auto h = list(a, "history", 2);
      hist = Eigen::Vector2d(h[0], h[1]);
      x0 = hist;
    }
    if (a.has("initial")) {
      const auto h = list(a, "initial", 2);
      x0 = Eigen::Vector2d(h[0], h[1]);
    }
    const Trajectory tr = simulateDelayedLoop(*s.model, ls, hist, x0, so);
    auto f = openOut(a.v.at("out"));
    f << "t,v,r,beta\n";
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      f << csv(tr.t[k]) << "," << csv(tr.x[k][0]) << "," << csv(tr.x[k][1]) << ","
        << csv(std::atan(tr.x[k][0] / s.u)) << "\n";
    f.close();
    PlantMatrix M = s.M;
    const double mre = delay_stability::rightmostRoots(rankOne(M, ls.kv, ls.kr, tau)).max_re;
    const double rate =
        fittedExponent(tr, Eigen::Vector2d(s.eq.v, s.eq.r), 0.3 * so.duration, so.duration);
    if (json)
      out << "{\"v0\": " << num(s.eq.v) << ", \"r0\": " << num(s.eq.r)
          << ", \"max_re\": " << num(mre) << ", \"fitted_rate\": " << num(rate)
          << ", \"diverged\": " << (tr.diverged ? "true" : "false") << "}\n";
    if (a.has("png")) return plot("simulate", a.v.at("out"), a.v.at("png"), err);
    return 0;
  }
  throw UsageError("unknown command '" + c + "'");
}

}  // namespace

int runVscStability(int argc, char** argv, std::ostream& out, std::ostream& err) {
  try {
    const Args a = parse(argc, argv);
    if (a.command == "help") {
      out << kUsage;
      return 0;
    }
    return run(a, out, err);
  } catch (const UsageError& e) {
    err << "vsc_stability: " << e.what() << "\n";
    return 2;
  } catch (const sim_core::ParamError& e) {
    err << "vsc_stability: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "vsc_stability: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace vsc_delay
