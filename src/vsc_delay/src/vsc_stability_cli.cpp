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
#include "delay_stability/cli.h"
#include "delay_stability/dde_roots.h"
#include "delay_stability/parallel_for.h"
#include "delay_stability/tool_process.h"
#include "sim_core/json.h"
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

using delay_stability::AxisRules;
using delay_stability::cli::axis;
using sim_core::Range;
using sim_core::cli::Args;
using sim_core::cli::UsageError;
using sim_core::json::Json;
using sim_core::json::number;

// A number in the text output, plot titles and arguments (17 digits, null when not finite).
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string opt(const std::optional<double>& v) { return v ? num(*v) : "null"; }

void print(std::ostream& out, const Json& j) { out << sim_core::json::text(j) << "\n"; }

// The allowed ranges of the numeric flags.
const Range kSpeedRange = {0.0, 100.0, true, false};     // --speed (0, 100] [m/s]
const Range kSteerRange = Range::open(-1.0, 1.0);        // --steer (-1, 1) [rad]
const Range kGainRange = Range::closed(-1e3, 1e3);       // --gains KV,KR
const Range kStateRange = Range::closed(-100.0, 100.0);  // --history/--initial V [m/s],R [rad/s]
const Range kZetaRange = Range::closed(-100.0, 100.0);   // --zeta decay rates [1/s]
const Range kLevelRange = {0.0, 60.0, true, false};      // --levels (0, 60] [s]
std::string csv(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

const char* kUsage =
    "usage: vsc_stability COMMAND [flags]  (paper 003; see the package README)\n"
    "  vsc_stability linear --params F --speed U [--json]\n"
    "  vsc_stability equilibria --params F --speed U --steer D [--equilibrium I] [--json] "
    "[--linear]\n"
    "  vsc_stability roots --params F --speed U [--steer D] [--equilibrium I] --gains KV,KR\n"
    "                      --delay TAU [--count K] [--json] [--linear]\n"
    "  vsc_stability zeta-max --params F --speed U [--steer D] [--equilibrium I] --delay TAU\n"
    "                         [--json] [--linear]\n"
    "  vsc_stability chart --params F --speed U [--steer D] [--equilibrium I] --delay TAU --kv "
    "A:B:N\n"
    "                      --kr A:B:N --out F.csv [--png F.png] [--zeta z1,z2,...] [--threads T]\n"
    "                      [--json] [--linear]\n"
    "  vsc_stability dcurves --params F --speed U [--steer D] [--equilibrium I] --delay TAU\n"
    "                        [--zeta z1,z2,...] --kv A:B:N --kr A:B:N [--omega-max W] [--n N]\n"
    "                        --out F.csv [--json] [--linear]\n"
    "  vsc_stability zeta-curve --params F --speed U [--steer D] [--equilibrium I] --tau A:B:N\n"
    "                           --out F.csv [--png F.png] [--json] [--linear]\n"
    "  vsc_stability phase-plane --params F --speed U [--steer D] [--equilibrium I] --gains KV,KR\n"
    "                            --delay TAU [--beta A:B:N] [--yaw A:B:N] [--duration S] [--dt S]\n"
    "                            --out F.csv [--png F.png] [--threads T] [--json] [--linear]\n"
    "  vsc_stability global-map --params F --speed U [--steer D] [--equilibrium I] --delay TAU\n"
    "                           --kv A:B:N --kr A:B:N --out F.csv [--png F.png] [--threads T]\n"
    "                           [--json] [--linear]\n"
    "  vsc_stability simulate --params F --speed U [--steer D] [--equilibrium I] --gains KV,KR\n"
    "                         --delay TAU [--history V,R] [--initial V,R] [--duration S] [--dt S]\n"
    "                         --out F.csv [--png F.png] [--json] [--linear]\n"
    "  vsc_stability delay-margin --params F --speed U [--steer D] [--equilibrium I] --gains "
    "KV,KR\n"
    "                             [--json] [--linear]\n"
    "  vsc_stability margin-chart --params F --speed U [--steer D] [--equilibrium I] --kv A:B:N\n"
    "                             --kr A:B:N [--levels t1,t2,...] --out F.csv [--png F.png]\n"
    "                             [--threads T] [--json] [--linear]\n"
    "U > 0 [m/s], D steering angle [rad], TAU delays [s]; --help (-h) prints this (after a\n"
    "command: that command's usage).\n";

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
  const sim_core::ParamMap file = sim_core::loadParamFile(a.get("params"));
  s.p = VscParams::fromParams(file);
  file.declare("tyre_model");  // the plant's choice; here --linear chooses
  sim_core::rejectUnknownKeys(file);
  s.u = checkSpeed(a.number("speed", kSpeedRange, "m/s"));
  s.delta = checkSteering(a.numberOr("steer", 0.0, kSteerRange, "rad"));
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
      const int i = a.integer("equilibrium", 0, static_cast<int>(s.all.size()) - 1, 0);
      s.eq = s.all[i];
    } else {
      s.eq = principalEquilibrium(s.all);
    }
    s.M.A = s.eq.J;
  }
  return s;
}

double delayArg(const Args& a) { return a.numberOr("delay", 0.0, Range::closed(0.0, 60.0), "s"); }

std::ofstream openOut(const std::string& path) { return sim_core::cli::openOutput(path, "out"); }

// Grid flags: A:B:N (need_n) or A:B[:N] (2 values by default), N <= max_n, B > A.
AxisRules axisRules(bool need_n, int max_n = 2000) {
  AxisRules r;
  r.n_optional = !need_n;
  r.default_n = 2;
  r.max_n = max_n;
  r.increasing = true;
  return r;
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
                  const std::vector<double>& zetas, const delay_stability::GridAxis& kv,
                  const delay_stability::GridAxis& kr, double wmax, int n) {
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

Json eqJson(const Equilibrium& e) {
  return Json{{"v", number(e.v)},
              {"r", number(e.r)},
              {"beta", number(e.beta)},
              {"b0", number(e.b0)},
              {"c0", number(e.c0)},
              {"type", e.type},
              {"alpha_f", number(e.alpha_f)},
              {"alpha_r", number(e.alpha_r)}};
}

const char* modelName(const Setup& s) { return s.linear ? "linear" : "pac2002"; }

std::vector<double> gainsArg(const Args& a) { return a.list("gains", 2, kGainRange, "KV,KR"); }

int cmdDelayMargin(const Args& a, const Setup& s, std::ostream& out) {
  const auto g = gainsArg(a);
  const delay_stability::DelayMarginResult r = vscDelayMargin(s.M, g[0], g[1]);
  if (a.flag("json")) {
    Json omegas = Json::array();
    for (double w : r.crossing_omegas) omegas.push_back(number(w));
    print(out, Json{{"tau_margin", number(r.tau_margin)},
                    {"omega", number(r.omega)},
                    {"method", r.method},
                    {"crossing_omegas", omegas},
                    {"max_re_0", number(r.max_re_0)},
                    {"stable_without_delay", r.max_re_0 < 0},
                    {"kv", number(g[0])},
                    {"kr", number(g[1])},
                    {"model", modelName(s)},
                    {"v0", number(s.eq.v)},
                    {"r0", number(s.eq.r)}});
  } else {
    delay_stability::writeMarginLine(out, r.tau_margin, r.omega, r.method, r.max_re_0);
  }
  return 0;
}

int cmdMarginChart(const Args& a, const Setup& s, std::ostream& out, std::ostream& err) {
  const delay_stability::GridAxis kv = axis(a, "kv", axisRules(true)),
                                  kr = axis(a, "kr", axisRules(true));
  const std::vector<double> levels =
      a.has("levels") ? a.list("levels", 0, kLevelRange) : std::vector<double>{};
  const int threads = a.integer("threads", 1, 64, 2);
  std::vector<double> xs, ys;
  for (int i = 0; i < kv.n; ++i) xs.push_back(kv.at(i));
  for (int j = 0; j < kr.n; ++j) ys.push_back(kr.at(j));
  delay_stability::ProgressEta pb(err, "margin-chart", "points");
  const auto t0 = std::chrono::steady_clock::now();
  const delay_stability::MarginMap map(vscAffineLoop(s.M));
  const auto pts = map.grid(xs, ys, threads, std::ref(pb));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    delay_stability::writeMarginCsv(a.get("out"), pts, "kv", "kr");
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--out: ") + e.what());
  }
  if (a.flag("json")) {
    Json j = delay_stability::marginJson(pts, levels);
    j["seconds"] = number(secs);
    j["threads"] = threads;
    j["out"] = a.get("out");
    print(out, j);
  }
  if (!a.has("png")) return 0;
  std::string lv;
  for (double l : levels) lv += (lv.empty() ? "" : ",") + num(l);
  const std::string title = "delay margin: u = " + num(s.u) + " m/s, delta = " + num(s.delta) +
                            " rad, " + (s.linear ? "linear" : "PAC2002 Jacobian");
  std::vector<std::string> args = {"--csv", a.get("out"), "--png", a.get("png"), "--title", title};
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

int threadsArg(const Args& a) { return a.integer("threads", 1, 64, 2); }

LoopSetup loopSetup(const Setup& s, double tau) {
  LoopSetup ls;
  ls.delta = s.delta;
  ls.u = s.u;
  ls.tau = tau;
  ls.v0 = s.eq.v;
  ls.r0 = s.eq.r;
  return ls;
}

SimOptions simOptions(const Args& a) {
  SimOptions so;
  so.duration = a.numberOr("duration", 10.0, Range::closed(1e-3, 1e4), "s");
  so.dt_max = a.numberOr("dt", 0.005, Range::closed(1e-5, 0.1), "s");
  return so;
}

int cmdLinear(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const bool json = a.flag("json");
  const Setup s = setup(a, false);
  const PlantMatrix M = linearMatrix(s.p, s.u);
  const auto ucr = criticalSpeed(s.p);
  const auto tcr = criticalDelay(M.b0(), M.c0());
  const auto ts = tauStar(M.b0(), M.c0());
  if (json) {
    print(out, Json{{"a11", number(M.A(0, 0))},
                    {"a12", number(M.A(0, 1))},
                    {"a21", number(M.A(1, 0))},
                    {"a22", number(M.A(1, 1))},
                    {"b0", number(M.b0())},
                    {"c0", number(M.c0())},
                    {"u_cr", number(ucr)},
                    {"tau_cr", number(tcr)},
                    {"tau_star", number(ts)},
                    {"understeer_moment", number(s.p.understeerMoment())},
                    {"characteristic", s.p.understeerMoment() > 0 ? "oversteer" : "understeer"}});
  } else {
    out << "A (13) = [" << M.A(0, 0) << " " << M.A(0, 1) << "; " << M.A(1, 0) << " " << M.A(1, 1)
        << "]\n"
        << "b0 = " << M.b0() << ", c0 = " << M.c0()
        << "\nC_f a - C_r b = " << s.p.understeerMoment() << " N m\nu_cr = " << opt(ucr)
        << " m/s, tau_cr = " << opt(tcr) << " s, tau_star = " << opt(ts) << " s\n";
  }
  return 0;
}

int cmdEquilibria(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  if (json) {
    Json eqs = Json::array();
    for (const auto& e : s.all) eqs.push_back(eqJson(e));
    int pi = 0;
    for (std::size_t i = 0; i < s.all.size(); ++i)
      if (s.all[i].v == s.eq.v && s.all[i].r == s.eq.r) pi = static_cast<int>(i);
    print(out, Json{{"equilibria", eqs}, {"principal", pi}, {"model", modelName(s)}});
  } else {
    for (const auto& e : s.all)
      out << "v = " << e.v << " m/s, r = " << e.r << " rad/s, beta = " << e.beta
          << " rad: " << e.type << "\n";
  }
  return 0;
}

int cmdRoots(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  const auto g = gainsArg(a);
  delay_stability::RootOptions o;
  o.count = a.integer("count", 1, 100, 6);
  const auto sys = rankOne(s.M, g[0], g[1], tau);
  const auto res = delay_stability::rightmostRoots(sys, o);
  const int stepan = stepanCount(s.M, g[0], g[1], tau);
  const int spectral = delay_stability::unstableRootCount(sys);
  if (json) {
    print(out, Json{{"roots", sim_core::json::roots(res.roots)},
                    {"max_re", number(res.max_re)},
                    {"stable", res.max_re < 0},
                    {"unstable_roots", spectral},
                    {"stepan_count", stepan < 0 ? Json(nullptr) : Json(stepan)},
                    {"converged", res.converged},
                    {"v0", number(s.eq.v)},
                    {"r0", number(s.eq.r)}});
  } else {
    for (const auto& z : res.roots)
      out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i\n";
    out << "max_re = " << res.max_re << (res.max_re < 0 ? " (stable)" : " (unstable)")
        << ", unstable roots " << spectral << ", Stepan's count " << stepan << "\n";
  }
  return 0;
}

int cmdZetaMax(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  if (!(tau > 0.0))
    throw UsageError("--delay must be > 0 for zeta-max (no delay: unbounded decay rate)");
  const DecayOptimum o = optimiseDecay(s.M, tau);
  if (json) {
    print(out, Json{{"zeta_max", number(o.zeta)},
                    {"kv", number(o.kv)},
                    {"kr", number(o.kr)},
                    {"formula", number(o.formula41)},
                    {"formula_44", number(o.formula44)},
                    {"tau_star", number(o.tau_star)},
                    {"method", o.method},
                    {"omega", number(o.omega)},
                    {"engine_max_re", number(o.engine_max_re)},
                    {"v0", number(s.eq.v)},
                    {"r0", number(s.eq.r)}});
  } else {
    out << "zeta_max = " << o.zeta << " 1/s at k_v = " << o.kv << ", k_r = " << o.kr << " ("
        << o.method << ")\neq. (41): " << opt(o.formula41) << ", eq. (44): " << opt(o.formula44)
        << ", tau_star = " << opt(o.tau_star) << "\n";
  }
  return 0;
}

int cmdChart(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  const int threads = threadsArg(a);
  const delay_stability::GridAxis kv = axis(a, "kv", axisRules(true)),
                                  kr = axis(a, "kr", axisRules(true));
  delay_stability::ProgressEta pb(err, "chart", "points");
  ChartStats st;
  const auto pts = computeChart(s.M, tau, kv, kr, threads, std::ref(pb), &st);
  auto f = openOut(a.get("out"));
  f << "kv,kr,max_re,unstable_roots\n";
  for (const auto& p : pts)
    f << csv(p.kv) << "," << csv(p.kr) << "," << csv(p.max_re) << "," << p.unstable << "\n";
  f.close();
  std::vector<double> zetas = {0.0};
  if (a.has("zeta"))
    for (double z : a.list("zeta", 0, kZetaRange)) zetas.push_back(z);
  const std::string dc = sidecar(a.get("out"), "_dcurves.csv");
  {
    auto g = openOut(dc);
    writeDcurves(g, s.M, tau, zetas, kv, kr, tau > 0 ? 4.0 * M_PI / tau : 100.0, 4000);
  }
  err << "chart: " << st.points << " points, " << st.engine_calls << " engine solves\n";
  if (json)
    print(out, Json{{"points", st.points}, {"engine_calls", st.engine_calls}, {"dcurves", dc}});
  if (a.has("png")) return plot("chart", a.get("out"), a.get("png"), err);
  return 0;
}

int cmdDcurves(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  const delay_stability::GridAxis kv = axis(a, "kv", axisRules(false)),
                                  kr = axis(a, "kr", axisRules(false));
  std::vector<double> zetas =
      a.has("zeta") ? a.list("zeta", 0, kZetaRange) : std::vector<double>{0.0};
  const double wmax = a.numberOr("omega-max", tau > 0 ? 4.0 * M_PI / tau : 100.0,
                                 Range::closed(1e-6, 1e6), "rad/s");
  const int n = a.integer("n", 2, 1000000, 4000);
  auto f = openOut(a.get("out"));
  writeDcurves(f, s.M, tau, zetas, kv, kr, wmax, n);
  if (json) print(out, Json{{"out", a.get("out")}});
  return 0;
}

int cmdZetaCurve(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const delay_stability::GridAxis tg = axis(a, "tau", axisRules(true, 500));
  if (!(tg.lo > 0.0)) throw UsageError("--tau: delays must be > 0");
  const auto ts = tauStar(s.M.b0(), s.M.c0());
  const auto tb = tauBar(s.M.b0(), s.M.c0());
  delay_stability::ProgressEta pb(err, "zeta-curve", "delays");
  auto f = openOut(a.get("out"));
  f << "tau,zeta_41,zeta_44,zeta_num,kv,kr,method\n";
  for (int i = 0; i < tg.n; ++i) {
    const double t = tg.at(i);
    const DecayOptimum o = optimiseDecay(s.M, t);
    f << csv(t) << "," << (o.formula41 ? csv(*o.formula41) : "nan") << ","
      << (o.formula44 ? csv(*o.formula44) : "nan") << "," << csv(o.zeta) << "," << csv(o.kv) << ","
      << csv(o.kr) << "," << o.method << "\n";
    pb(i + 1, tg.n);
  }
  f.close();
  {
    auto m = openOut(sidecar(a.get("out"), "_marks.csv"));
    m << "name,tau,zeta\n";
    if (ts) m << "tau_star," << csv(*ts) << ",nan\n";
    if (tb)
      m << "tau_bar," << csv(*tb) << "," << csv(*zetaMaxTripleRoot(s.M.b0(), s.M.c0(), *tb))
        << "\n";
  }
  if (json)
    print(out, Json{{"tau_star", number(ts)},
                    {"tau_bar", number(tb)},
                    {"b0", number(s.M.b0())},
                    {"c0", number(s.M.c0())}});
  else
    out << "tau_star = " << opt(ts) << " s, tau_bar = " << opt(tb) << " s\n";
  if (a.has("png")) return plot("zeta-curve", a.get("out"), a.get("png"), err);
  return 0;
}

int cmdPhasePlane(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  const int threads = threadsArg(a);
  LoopSetup ls = loopSetup(s, tau);
  SimOptions so = simOptions(a);
  const auto need_gains = [&]() { return gainsArg(a); };
  const auto g = need_gains();
  ls.kv = g[0];
  ls.kr = g[1];
  delay_stability::GridAxis gb{-0.3, 0.3, 20}, gy{s.eq.r - 0.8, s.eq.r + 0.8, 20};
  if (a.has("beta")) gb = axis(a, "beta", axisRules(true, 200));
  if (a.has("yaw")) gy = axis(a, "yaw", axisRules(true, 200));
  if (gb.lo <= -1.5 || gb.hi >= 1.5) throw UsageError("--beta: allowed within (-1.5, 1.5) rad");
  std::vector<Eigen::Vector2d> starts;
  for (int i = 0; i < gb.n; ++i)
    for (int j = 0; j < gy.n; ++j) starts.emplace_back(gb.at(i), gy.at(j));
  so.sample_every = std::max(1, static_cast<int>(0.02 / so.dt_max));
  err << "phase-plane: " << starts.size() << " trajectories of " << so.duration << " s\n";
  const auto trs = phasePlane(*s.model, ls, starts, so, threads);
  auto f = openOut(a.get("out"));
  f << "id,t,beta,r\n";
  for (std::size_t i = 0; i < trs.size(); ++i)
    for (std::size_t k = 0; k < trs[i].t.size(); ++k)
      f << i << "," << csv(trs[i].t[k]) << "," << csv(std::atan(trs[i].x[k][0] / s.u)) << ","
        << csv(trs[i].x[k][1]) << "\n";
  f.close();
  const auto eqs = EquilibriumFinder(*s.model, s.delta, s.u).find(ls.kv, ls.kr, ls.v0, ls.r0);
  auto e = openOut(sidecar(a.get("out"), "_equilibria.csv"));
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
  auto m = openOut(sidecar(a.get("out"), "_meta.csv"));
  m << "key,value\nu," << csv(s.u) << "\ndelta," << csv(s.delta) << "\nkv," << csv(ls.kv) << "\nkr,"
    << csv(ls.kr) << "\ntau," << csv(tau) << "\nr_steady_max,"
    << csv(std::min(s.p.mu_f, s.p.mu_r) * s.p.g / s.u) << "\n";
  m.close();
  int diverged = 0;
  for (const auto& t : trs) diverged += t.diverged;
  if (json)
    print(out,
          Json{{"trajectories", trs.size()}, {"diverged", diverged}, {"equilibria", eqs.size()}});
  if (a.has("png")) return plot("phase-plane", a.get("out"), a.get("png"), err);
  return 0;
}

int cmdGlobalMap(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  const int threads = threadsArg(a);
  if (s.linear) throw UsageError("--linear: global-map needs the non-linear (PAC2002) model");
  const delay_stability::GridAxis kv = axis(a, "kv", axisRules(true, 1000)),
                                  kr = axis(a, "kr", axisRules(true, 1000));
  delay_stability::ProgressEta pb(err, "global-map", "points");
  const auto pts =
      computeGlobalMap(*s.model, s.delta, s.u, s.eq, tau, kv, kr, threads, std::ref(pb));
  auto f = openOut(a.get("out"));
  f << "kv,kr,max_re,unstable_roots,equilibria,saddles,beta_u,epsilon,class\n";
  for (const auto& p : pts)
    f << csv(p.kv) << "," << csv(p.kr) << "," << csv(p.max_re) << "," << p.unstable << ","
      << p.equilibria << "," << p.saddles << "," << csv(p.beta_u) << "," << csv(p.epsilon) << ","
      << p.cls << "\n";
  f.close();
  if (json) {
    int n1 = 0;
    for (const auto& p : pts) n1 += p.cls == 1;
    print(out, Json{{"points", pts.size()}, {"globally_stable", n1}});
  }
  if (a.has("png")) return plot("global-map", a.get("out"), a.get("png"), err);
  return 0;
}

int cmdSimulate(const Args& a, std::ostream& out, std::ostream& err) {
  const bool json = a.flag("json");
  const Setup s = setup(a);
  const double tau = delayArg(a);
  LoopSetup ls = loopSetup(s, tau);
  SimOptions so = simOptions(a);
  const auto need_gains = [&]() { return gainsArg(a); };
  const auto g = need_gains();
  ls.kv = g[0];
  ls.kr = g[1];
  Eigen::Vector2d hist(s.eq.v, s.eq.r), x0 = hist;
  if (a.has("history")) {
    const auto h = a.list("history", 2, kStateRange, "V,R");
    hist = Eigen::Vector2d(h[0], h[1]);
    x0 = hist;
  }
  if (a.has("initial")) {
    const auto h = a.list("initial", 2, kStateRange, "V,R");
    x0 = Eigen::Vector2d(h[0], h[1]);
  }
  const Trajectory tr = simulateDelayedLoop(*s.model, ls, hist, x0, so);
  auto f = openOut(a.get("out"));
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
    print(out, Json{{"v0", number(s.eq.v)},
                    {"r0", number(s.eq.r)},
                    {"max_re", number(mre)},
                    {"fitted_rate", number(rate)},
                    {"diverged", tr.diverged}});
  if (a.has("png")) return plot("simulate", a.get("out"), a.get("png"), err);
  return 0;
}

int cmdDelayMarginTool(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  return cmdDelayMargin(a, setup(a), out);
}

int cmdMarginChartTool(const Args& a, std::ostream& out, std::ostream& err) {
  return cmdMarginChart(a, setup(a), out, err);
}

// The analyses of one operating point: the linear model, the equilibria, the spectrum and the
// best decay rate.
void addPointCommands(sim_core::cli::Tool& t) {
  t.commands.push_back({"linear",
                        "  vsc_stability linear --params F --speed U [--json]\n",
                        {"params", "speed"},
                        {"json"},
                        {"params", "speed"},
                        cmdLinear});
  t.commands.push_back({"equilibria",
                        "  vsc_stability equilibria --params F --speed U --steer D "
                        "[--equilibrium I] [--json] [--linear]\n",
                        {"params", "speed", "steer", "equilibrium"},
                        {"json", "linear"},
                        {"params", "speed", "steer"},
                        cmdEquilibria});
  t.commands.push_back(
      {"roots",
       "  vsc_stability roots --params F --speed U [--steer D] [--equilibrium I] --gains KV,KR\n"
       "                      --delay TAU [--count K] [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "gains", "delay", "count"},
       {"json", "linear"},
       {"params", "speed", "gains", "delay"},
       cmdRoots});
  t.commands.push_back(
      {"zeta-max",
       "  vsc_stability zeta-max --params F --speed U [--steer D] [--equilibrium I] --delay TAU\n"
       "                         [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "delay"},
       {"json", "linear"},
       {"params", "speed", "delay"},
       cmdZetaMax});
}

// The gain-plane charts: the grid chart with its D-curves, and the D-curves alone.
void addChartCommands(sim_core::cli::Tool& t) {
  t.commands.push_back({"chart",
                        "  vsc_stability chart --params F --speed U [--steer D] [--equilibrium "
                        "I] --delay TAU --kv A:B:N\n"
                        "                      --kr A:B:N --out F.csv [--png F.png] [--zeta "
                        "z1,z2,...] [--threads T]\n"
                        "                      [--json] [--linear]\n",
                        {"params", "speed", "steer", "equilibrium", "delay", "kv", "kr", "out",
                         "png", "zeta", "threads"},
                        {"json", "linear"},
                        {"params", "speed", "delay", "kv", "kr", "out"},
                        cmdChart});
  t.commands.push_back(
      {"dcurves",
       "  vsc_stability dcurves --params F --speed U [--steer D] [--equilibrium I] --delay TAU\n"
       "                        [--zeta z1,z2,...] --kv A:B:N --kr A:B:N [--omega-max W] [--n "
       "N]\n"
       "                        --out F.csv [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "delay", "zeta", "kv", "kr", "omega-max", "n",
        "out"},
       {"json", "linear"},
       {"params", "speed", "delay", "kv", "kr", "out"},
       cmdDcurves});
}

// Sweeps and simulations: the decay rate over the delay, the phase plane, the global map and a
// time response.
void addSweepCommands(sim_core::cli::Tool& t) {
  t.commands.push_back(
      {"zeta-curve",
       "  vsc_stability zeta-curve --params F --speed U [--steer D] [--equilibrium I] --tau "
       "A:B:N\n"
       "                           --out F.csv [--png F.png] [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "tau", "out", "png"},
       {"json", "linear"},
       {"params", "speed", "tau", "out"},
       cmdZetaCurve});
  t.commands.push_back({"phase-plane",
                        "  vsc_stability phase-plane --params F --speed U [--steer D] "
                        "[--equilibrium I] --gains KV,KR\n"
                        "                            --delay TAU [--beta A:B:N] [--yaw A:B:N] "
                        "[--duration S] [--dt S]\n"
                        "                            --out F.csv [--png F.png] [--threads T] "
                        "[--json] [--linear]\n",
                        {"params", "speed", "steer", "equilibrium", "gains", "delay", "beta", "yaw",
                         "duration", "dt", "out", "png", "threads"},
                        {"json", "linear"},
                        {"params", "speed", "gains", "delay", "out"},
                        cmdPhasePlane});
  t.commands.push_back(
      {"global-map",
       "  vsc_stability global-map --params F --speed U [--steer D] [--equilibrium I] --delay "
       "TAU\n"
       "                           --kv A:B:N --kr A:B:N --out F.csv [--png F.png] [--threads "
       "T]\n"
       "                           [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "delay", "kv", "kr", "out", "png", "threads"},
       {"json", "linear"},
       {"params", "speed", "delay", "kv", "kr", "out"},
       cmdGlobalMap});
  t.commands.push_back(
      {"simulate",
       "  vsc_stability simulate --params F --speed U [--steer D] [--equilibrium I] --gains "
       "KV,KR\n"
       "                         --delay TAU [--history V,R] [--initial V,R] [--duration S] "
       "[--dt S]\n"
       "                         --out F.csv [--png F.png] [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "gains", "delay", "history", "initial",
        "duration", "dt", "out", "png"},
       {"json", "linear"},
       {"params", "speed", "gains", "delay", "out"},
       cmdSimulate});
}

// The delay margins: at one gain pair, and over the gain plane.
void addMarginCommands(sim_core::cli::Tool& t) {
  t.commands.push_back({"delay-margin",
                        "  vsc_stability delay-margin --params F --speed U [--steer D] "
                        "[--equilibrium I] --gains KV,KR\n"
                        "                             [--json] [--linear]\n",
                        {"params", "speed", "steer", "equilibrium", "gains"},
                        {"json", "linear"},
                        {"params", "speed", "gains"},
                        cmdDelayMarginTool});
  t.commands.push_back(
      {"margin-chart",
       "  vsc_stability margin-chart --params F --speed U [--steer D] [--equilibrium I] --kv "
       "A:B:N\n"
       "                             --kr A:B:N [--levels t1,t2,...] --out F.csv [--png F.png]\n"
       "                             [--threads T] [--json] [--linear]\n",
       {"params", "speed", "steer", "equilibrium", "kv", "kr", "levels", "out", "png", "threads"},
       {"json", "linear"},
       {"params", "speed", "kv", "kr", "out"},
       cmdMarginChartTool});
}

// The commands, in the order of the usage text (unknown-command errors list them so).
const sim_core::cli::Tool& tool() {
  static const sim_core::cli::Tool t = [] {
    sim_core::cli::Tool t;
    t.name = "vsc_stability";
    t.usage = kUsage;
    addPointCommands(t);
    addChartCommands(t);
    addSweepCommands(t);
    addMarginCommands(t);
    return t;
  }();
  return t;
}

}  // namespace

int runVscStability(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return sim_core::cli::runTool(tool(), argc, argv, out, err);
}

}  // namespace vsc_delay
