// trailer_stability command-line tool (see trailer_stability_cli.h).
#include "trailer_control/trailer_stability_cli.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "delay_stability/boundary_io.h"
#include "delay_stability/cli.h"
#include "delay_stability/delay_margin.h"
#include "delay_stability/parallel_for.h"
#include "delay_stability/tool_process.h"
#include "sim_core/json.h"
#include "sim_core/param_file.h"
#include "trailer_control/control_law.h"
#include "trailer_control/trailer_boundary.h"
#include "trailer_control/trailer_stability.h"
#include "trailer_model/car_trailer_params.h"

namespace trailer_control {

namespace {

using sim_core::ParamError;
using sim_core::Range;
using sim_core::cli::Args;
using sim_core::cli::UsageError;
using sim_core::json::Json;
using sim_core::json::number;

// The allowed ranges of the numeric flags (the controller's own ranges where it has one).
const Range kDelayRange = Range::closed(0.0, 60.0);      // --delay [s]
const Range kFilterRange = ControlLimits::filter();      // --filter [s]
const Range kSampleRange = ControlLimits::period();      // --sample [s]
const Range kLagRange = Range::closed(0.0, 10.0);        // --lag [s]
const Range kSpeedRange = Range::closed(-100.0, 100.0);  // --speed [m/s], not 0
const Range kLevelRange = {0.0, 100.0, true, false};     // --levels (0, 100] [s]

const char* kUsage =
    "usage:\n"
    "  trailer_stability roots    --params F --speed V --gains PY,Ppsi1,Ppsi2 [--delay TAU]\n"
    "                             [--filter T_f] [--sample T_s] [--lag T_a] [--count K] [--json]\n"
    "  trailer_stability optimize --params F --speed V --ppsi2 P [--delay TAU] [--filter T_f]\n"
    "                             [--sample T_s] [--lag T_a] [--py A:B[:N]] [--ppsi1 A:B[:N]]\n"
    "                             [--json]\n"
    "  trailer_stability chart    --params F --speed V --ppsi2 P --py A:B:N --ppsi1 A:B:N\n"
    "                             [--delay TAU] [--filter T_f] [--sample T_s] [--lag T_a]\n"
    "                             --out chart.csv [--png chart.png] [--threads T] [--json]\n"
    "  trailer_stability boundary --params F --speed V --ppsi2 P --py A:B --ppsi1 A:B\n"
    "                             [--delay TAU] [--filter T_f] [--sample T_s] [--lag T_a]\n"
    "                             --out boundary.csv [--json]\n"
    "  trailer_stability delay-margin --params F --speed V --gains PY,Ppsi1,Ppsi2 [--filter T_f]\n"
    "                             [--lag T_a] [--json]\n"
    "  trailer_stability margin-chart --params F --speed V --ppsi2 P --py A:B:N --ppsi1 A:B:N\n"
    "                             [--filter T_f] [--lag T_a] [--levels t1,t2,...] --out m.csv\n"
    "                             [--png m.png] [--threads T] [--json]\n"
    "V < 0 is reversing; delay, filter time constant, sampling period and actuator lag in s\n"
    "(default 0). --help (-h) prints this.\n";

int threadsFlag(const Args& a) { return a.integer("threads", 1, 64, 2); }

// Flag values validated by the core are re-labelled with the flag's name.
LoopOptions loopOptions(const Args& a) {
  LoopOptions o;
  o.tau = a.numberOr("delay", 0.0, kDelayRange, "s");
  o.T_f = a.numberOr("filter", 0.0, kFilterRange, "s");
  o.T_s = a.numberOr("sample", 0.0, kSampleRange, "s");
  o.T_a = a.numberOr("lag", 0.0, kLagRange, "s");
  try {
    validate(o);
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --") + e.key() + ": " + e.what());
  }
  return o;
}

// A gain flag's value in the controller's own gain range (ControlLimits::gain(): the range the
// controller node accepts); far outside it the closed-loop matrices lose their meaning.
// --gains PY,Ppsi1,Ppsi2
std::vector<double> gainsFlag(const Args& a) {
  return a.list("gains", 3, ControlLimits::gain(), "PY,Ppsi1,Ppsi2");
}

double ppsi2Flag(const Args& a) { return a.number("ppsi2", ControlLimits::gain()); }

TrailerStability model(const Args& a) {
  const std::string file = a.get("params");
  const double V = a.number("speed", kSpeedRange, "m/s");
  try {
    trailer_model::checkSpeed(V, "speed");
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --speed: ") + e.what());
  }
  const sim_core::ParamMap map = sim_core::loadParamFile(file);
  const trailer_model::CarTrailerParams p = trailer_model::carTrailerParamsFromMap(map);
  sim_core::rejectUnknownKeys(map);  // the vehicle keys only
  return TrailerStability(p, V);
}

// The loop's fields of every JSON answer.
void addLoop(Json& j, double V, const LoopOptions& o) {
  j["speed"] = number(V);
  j["delay"] = number(o.tau);
  j["filter"] = number(o.T_f);
  j["sample"] = number(o.T_s);
  j["lag"] = number(o.T_a);
}

void addGains(Json& j, const std::vector<double>& g) {
  j["PY"] = number(g[0]);
  j["Ppsi1"] = number(g[1]);
  j["Ppsi2"] = number(g[2]);
}

void print(std::ostream& out, const Json& j) { out << sim_core::json::text(j) << "\n"; }

int cmdRoots(const Args& a, std::ostream& out) {
  const LoopOptions o = loopOptions(a);
  const std::vector<double> g = gainsFlag(a);
  const int count = a.integer("count", 1, 1000, 6);
  const TrailerStability m = model(a);
  const delay_stability::Spectrum s = m.spectrum({g[0], g[1], g[2]}, o, count);
  const bool stable = s.max_re < 0.0 && s.unstable == 0;
  if (a.flag("json")) {
    Json j{{"roots", sim_core::json::roots(s.roots)},
           {"max_re", number(s.max_re)},
           {"stable", stable},
           {"unstable_roots", s.unstable},
           {"converged", s.converged},
           {"nodes", s.nodes_used}};
    addGains(j, g);
    addLoop(j, m.speed(), o);
    print(out, j);
  } else {
    out << std::setprecision(12);
    for (const auto& z : s.roots)
      out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i\n";
    out << "max_re " << s.max_re << " (" << (stable ? "stable" : "unstable") << ", " << s.unstable
        << " unstable roots)\n";
  }
  return 0;
}

// "A:B" or "A:B:N" for the optimiser's box.
void boxAxis(const Args& a, const std::string& flag, double& lo, double& hi, int& n) {
  if (!a.has(flag)) return;
  std::string t = a.get(flag);
  if (std::count(t.begin(), t.end(), ':') == 1) t += ":" + std::to_string(n);
  delay_stability::GridAxis ax;
  try {
    ax = delay_stability::parseAxis(t, flag);
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --") + flag + ": " + e.what());
  }
  if (!(ax.hi > ax.lo)) throw UsageError("flag --" + flag + ": the search range needs A < B");
  lo = ax.lo;
  hi = ax.hi;
  n = std::max(3, ax.n);
}

int cmdOptimize(const Args& a, std::ostream& out, std::ostream& err) {
  const LoopOptions o = loopOptions(a);
  const double P2 = ppsi2Flag(a);
  delay_stability::Box2 box = defaultGainBox();
  delay_stability::OptimiseOptions opt;
  boxAxis(a, "py", box.x_lo, box.x_hi, opt.grid);
  boxAxis(a, "ppsi1", box.y_lo, box.y_hi, opt.grid);
  const TrailerStability m = model(a);
  err << "optimize: multi-start Nelder-Mead on a " << opt.grid << "x" << opt.grid
      << " grid, then tie/triple-root refinement\n";
  const delay_stability::OptimumResult r = optimiseGains(m, P2, o, box, opt);
  if (a.flag("json")) {
    Json j{{"PY", number(r.x)},
           {"Ppsi1", number(r.y)},
           {"max_re", number(r.f)},
           {"max_re_engine", number(r.f_engine)},
           {"triple_root", number(r.triple_root)},
           {"refinement", r.refinement},
           {"evaluations", r.evaluations},
           {"active_roots", sim_core::json::roots(r.active)},
           {"Ppsi2", number(P2)}};
    addLoop(j, m.speed(), o);
    print(out, j);
  } else {
    out << std::setprecision(12) << "PY " << r.x << " Ppsi1 " << r.y << " max_re " << r.f << " ("
        << r.refinement << ")\n";
  }
  return 0;
}

// chart --png: the exact boundaries of the chart window (the decay-rate levels stay from the
// grid) beside the CSV, then plot_chart.py; their file names go to `fields`. 0, or 1 when the plot
// failed.
int chartPng(const TrailerStability& m, double P2, const LoopOptions& o,
             const delay_stability::GridAxis& py, const delay_stability::GridAxis& p1,
             const std::string& outFile, const std::string& png, Json& fields, std::ostream& err) {
  std::vector<std::string> boundaryFiles;
  const delay_stability::GainWindow w{py.lo, py.hi, p1.lo, p1.hi};
  if (w.x_hi > w.x_lo && w.y_hi > w.y_lo) {
    try {
      const TrailerBoundary b = trailerBoundary(m, P2, o, w);
      const std::string bc = delay_stability::sidecarName(outFile, "_boundary.csv");
      const std::string rc2 = delay_stability::sidecarName(outFile, "_regions.csv");
      writeBoundaryCsv(bc, b.curves);
      writeRegionsCsv(rc2, b.regions);
      boundaryFiles = {"--boundary", bc, "--regions", rc2};
      fields = Json{{"boundary", bc}, {"regions", rc2}};
    } catch (const std::invalid_argument& e) {
      err << "chart: no exact boundary (" << e.what() << "); drawing the grid edges\n";
    }
  }
  const std::string script =
      delay_stability::findToolScript("trailer_control", "plot_chart.py", "TRAILER_STABILITY_PLOT");
  std::ostringstream title;
  title << "V = " << m.speed() << " m/s, P_psi2 = " << P2 << ", tau = " << o.tau
        << " s, T_f = " << o.T_f << " s, T_s = " << o.T_s << " s, T_a = " << o.T_a << " s";
  std::vector<std::string> args = {"--csv", outFile, "--png", png, "--title", title.str()};
  args.insert(args.end(), boundaryFiles.begin(), boundaryFiles.end());
  if (delay_stability::runPython(script, args) != 0) {
    err << "trailer_stability: plotting failed: " << script << " --csv " << outFile << "\n";
    return 1;
  }
  return 0;
}

int cmdChart(const Args& a, std::ostream& out, std::ostream& err) {
  const LoopOptions o = loopOptions(a);
  const double P2 = ppsi2Flag(a);
  delay_stability::GridAxis py, p1;
  try {
    py = delay_stability::parseAxis(a.get("py"), "py");
    p1 = delay_stability::parseAxis(a.get("ppsi1"), "ppsi1");
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --") + e.key() + ": " + e.what());
  }
  const std::string outFile = a.get("out");
  const int threads = threadsFlag(a);
  const TrailerStability m = model(a);
  std::ofstream csv(outFile);
  if (!csv) throw UsageError("flag --out: cannot write '" + outFile + "'");

  const auto t0 = std::chrono::steady_clock::now();
  ChartOptions co;
  co.threads = threads;
  co.progress = delay_stability::ProgressEta(err, "chart", "points");
  const std::vector<ChartPoint> pts = stabilityChart(m, P2, py, p1, o, co);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  csv << "PY,Ppsi1,max_re,unstable_roots\n" << std::setprecision(12);
  long stable = 0, unconverged = 0;
  for (const ChartPoint& p : pts) {
    csv << p.P_Y << "," << p.P_psi1 << "," << p.max_re << "," << p.unstable << "\n";
    if (p.unstable == 0 && p.max_re < 0) ++stable;
    if (!p.converged) ++unconverged;
  }
  csv.close();
  if (!csv) {
    err << "trailer_stability: writing '" << outFile << "' failed\n";
    return 1;
  }
  if (unconverged)
    err << "chart: warning: " << unconverged << " points did not pass the self-check\n";
  int rc = 0;
  Json boundaryFields = Json::object();
  if (a.has("png")) rc = chartPng(m, P2, o, py, p1, outFile, a.get("png"), boundaryFields, err);
  if (a.flag("json")) {
    Json j{
        {"points", pts.size()},    {"stable_points", stable}, {"unconverged_points", unconverged},
        {"seconds", number(secs)}, {"threads", threads},      {"out", outFile}};
    j.update(boundaryFields);
    j["Ppsi2"] = number(P2);
    addLoop(j, m.speed(), o);
    print(out, j);
  } else {
    err << "chart: " << pts.size() << " points in " << secs << " s -> " << outFile << "\n";
  }
  return rc;
}

// "A:B" (or "A:B:N", N ignored) for a gain window; an empty range is an error.
void windowAxis(const Args& a, const std::string& flag, double& lo, double& hi) {
  std::string t = a.get(flag);
  if (std::count(t.begin(), t.end(), ':') == 1) t += ":2";
  delay_stability::GridAxis ax;
  try {
    ax = delay_stability::parseAxis(t, flag);
  } catch (const ParamError& e) {
    throw UsageError(std::string("flag --") + flag + ": " + e.what());
  }
  if (!(ax.hi > ax.lo))
    throw UsageError("flag --" + flag + " = '" + a.get(flag) +
                     "': the window is empty, it needs A < B");
  lo = ax.lo;
  hi = ax.hi;
}

int cmdBoundary(const Args& a, std::ostream& out, std::ostream& err) {
  const LoopOptions o = loopOptions(a);
  const double P2 = ppsi2Flag(a);
  delay_stability::GainWindow w;
  windowAxis(a, "py", w.x_lo, w.x_hi);
  windowAxis(a, "ppsi1", w.y_lo, w.y_hi);
  const std::string outFile = a.get("out");
  const TrailerStability m = model(a);
  const auto t0 = std::chrono::steady_clock::now();
  TrailerBoundary b;
  try {
    b = trailerBoundary(m, P2, o, w);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("boundary: ") + e.what());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeBoundaryCsv(outFile, b.curves);
  if (a.flag("json")) {
    Json j = boundaryJson(b.curves, b.regions);
    j["singular_points"] = b.stats.singular_points;
    j["branch_ends"] = b.stats.branch_ends;
    j["omega_max"] = number(b.stats.omega_max);
    j["evaluations"] = b.stats.evaluations;
    j["seconds"] = number(secs);
    j["out"] = outFile;
    j["window"] =
        Json{{"PY", {number(w.x_lo), number(w.x_hi)}}, {"Ppsi1", {number(w.y_lo), number(w.y_hi)}}};
    j["Ppsi2"] = number(P2);
    addLoop(j, m.speed(), o);
    print(out, j);
  } else {
    long pts = 0;
    for (const auto& c : b.curves) pts += static_cast<long>(c.points.size());
    int stable = 0;
    for (const auto& r : b.regions) stable += r.unstable_roots == 0;
    err << "boundary: " << b.curves.size() << " curves, " << pts << " points, " << b.regions.size()
        << " regions (" << stable << " stable) in " << secs << " s -> " << outFile << "\n";
  }
  return 0;
}

int cmdDelayMargin(const Args& a, std::ostream& out) {
  const LoopOptions o = loopOptions(a);
  const std::vector<double> g = gainsFlag(a);
  const TrailerStability m = model(a);
  const delay_stability::DelayMarginResult r = trailerDelayMargin(m, {g[0], g[1], g[2]}, o);
  if (a.flag("json")) {
    Json omegas = Json::array();
    for (double w : r.crossing_omegas) omegas.push_back(number(w));
    Json j{{"tau_margin", number(r.tau_margin)},
           {"omega", number(r.omega)},
           {"method", r.method},
           {"crossing_omegas", omegas},
           {"max_re_0", number(r.max_re_0)},
           {"stable_without_delay", r.max_re_0 < 0}};
    addGains(j, g);
    j["speed"] = number(m.speed());
    j["filter"] = number(o.T_f);
    j["lag"] = number(o.T_a);
    print(out, j);
  } else {
    out << std::setprecision(12);
    delay_stability::writeMarginLine(out, r.tau_margin, r.omega, r.method, r.max_re_0);
  }
  return 0;
}

std::vector<double> levelList(const Args& a) {
  return a.has("levels") ? a.list("levels", 0, kLevelRange) : std::vector<double>{};
}

int cmdMarginChart(const Args& a, std::ostream& out, std::ostream& err) {
  LoopOptions o = loopOptions(a);
  const double P2 = ppsi2Flag(a);
  const delay_stability::GridAxis py = delay_stability::cli::axis(a, "py"),
                                  p1 = delay_stability::cli::axis(a, "ppsi1");
  const std::vector<double> levels = levelList(a);
  const std::string outFile = a.get("out");
  const int threads = threadsFlag(a);
  const TrailerStability m = model(a);
  std::vector<double> xs, ys;
  for (int i = 0; i < py.n; ++i) xs.push_back(py.at(i));
  for (int j = 0; j < p1.n; ++j) ys.push_back(p1.at(j));
  const auto t0 = std::chrono::steady_clock::now();
  const delay_stability::MarginMap map(trailerAffineLoop(m, P2, o));
  const std::vector<delay_stability::MarginPoint> pts =
      map.grid(xs, ys, threads, delay_stability::ProgressEta(err, "margin-chart", "points"));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    writeMarginCsv(outFile, pts);
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("flag --out: ") + e.what());
  }
  int rc = 0;
  if (a.has("png")) {
    const std::string script =
        delay_stability::findToolScript("delay_stability", "plot_margin.py", "TRAILER_MARGIN_PLOT");
    std::ostringstream title;
    title << "delay margin: V = " << m.speed() << " m/s, P_psi2 = " << P2 << ", T_f = " << o.T_f
          << " s, T_a = " << o.T_a << " s";
    std::string lv;
    for (double l : levels) {
      std::ostringstream t;
      t << std::setprecision(15) << l;  // as the levels were given
      lv += (lv.empty() ? "" : ",") + t.str();
    }
    std::vector<std::string> args = {"--csv",      outFile,   "--png",
                                     a.get("png"), "--title", title.str()};
    if (!lv.empty()) args.insert(args.end(), {"--levels", lv});
    if (delay_stability::runPython(script, args) != 0) {
      err << "trailer_stability: plotting failed: " << script << " --csv " << outFile << "\n";
      rc = 1;
    }
  }
  if (a.flag("json")) {
    Json j = marginJson(pts, levels);
    j["seconds"] = number(secs);
    j["threads"] = threads;
    j["out"] = outFile;
    j["Ppsi2"] = number(P2);
    j["speed"] = number(m.speed());
    j["filter"] = number(o.T_f);
    j["lag"] = number(o.T_a);
    print(out, j);
  } else {
    err << "margin-chart: " << pts.size() << " points in " << secs << " s -> " << outFile << "\n";
  }
  return rc;
}

int cmdRootsTool(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  return cmdRoots(a, out);
}
int cmdDelayMarginTool(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  return cmdDelayMargin(a, out);
}

const sim_core::cli::Tool& tool() {
  static const sim_core::cli::Tool t = [] {
    sim_core::cli::Tool t;
    t.name = "trailer_stability";
    t.usage = kUsage;
    t.aliases = {{"optimise", "optimize"}};
    t.commands.push_back(
        {"roots",
         "  trailer_stability roots    --params F --speed V --gains PY,Ppsi1,Ppsi2 [--delay TAU]\n"
         "                             [--filter T_f] [--sample T_s] [--lag T_a] [--count K] "
         "[--json]\n",
         {"params", "speed", "gains", "delay", "filter", "sample", "lag", "count"},
         {"json"},
         {},
         cmdRootsTool});
    t.commands.push_back(
        {"optimize",
         "  trailer_stability optimize --params F --speed V --ppsi2 P [--delay TAU] [--filter "
         "T_f]\n"
         "                             [--sample T_s] [--lag T_a] [--py A:B[:N]] [--ppsi1 "
         "A:B[:N]]\n"
         "                             [--json]\n",
         {"params", "speed", "ppsi2", "delay", "filter", "sample", "lag", "py", "ppsi1"},
         {"json"},
         {},
         cmdOptimize});
    t.commands.push_back(
        {"chart",
         "  trailer_stability chart    --params F --speed V --ppsi2 P --py A:B:N --ppsi1 A:B:N\n"
         "                             [--delay TAU] [--filter T_f] [--sample T_s] [--lag T_a]\n"
         "                             --out chart.csv [--png chart.png] [--threads T] [--json]\n",
         {"params", "speed", "ppsi2", "py", "ppsi1", "delay", "filter", "sample", "lag", "out",
          "png", "threads"},
         {"json"},
         {},
         cmdChart});
    t.commands.push_back(
        {"boundary",
         "  trailer_stability boundary --params F --speed V --ppsi2 P --py A:B --ppsi1 A:B\n"
         "                             [--delay TAU] [--filter T_f] [--sample T_s] [--lag T_a]\n"
         "                             --out boundary.csv [--json]\n",
         {"params", "speed", "ppsi2", "py", "ppsi1", "delay", "filter", "sample", "lag", "out"},
         {"json"},
         {},
         cmdBoundary});
    t.commands.push_back({"delay-margin",
                          "  trailer_stability delay-margin --params F --speed V --gains "
                          "PY,Ppsi1,Ppsi2 [--filter T_f]\n"
                          "                             [--lag T_a] [--json]\n",
                          {"params", "speed", "gains", "filter", "lag"},
                          {"json"},
                          {},
                          cmdDelayMarginTool});
    t.commands.push_back({"margin-chart",
                          "  trailer_stability margin-chart --params F --speed V --ppsi2 P --py "
                          "A:B:N --ppsi1 A:B:N\n"
                          "                             [--filter T_f] [--lag T_a] [--levels "
                          "t1,t2,...] --out m.csv\n"
                          "                             [--png m.png] [--threads T] [--json]\n",
                          {"params", "speed", "ppsi2", "py", "ppsi1", "filter", "lag", "levels",
                           "out", "png", "threads"},
                          {"json"},
                          {},
                          cmdMarginChart});
    return t;
  }();
  return t;
}

}  // namespace

int runTrailerStability(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return sim_core::cli::runTool(tool(), argc, argv, out, err);
}

}  // namespace trailer_control
