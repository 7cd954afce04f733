// dde_stability margin-chart: the delay margin of one delay of a system file over a grid of two
// other parameters or delays (see dde_stability_cli.h; CSV and JSON as trailer_stability
// margin-chart).
#include <chrono>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "delay_stability/dde_stability_cli.h"

namespace delay_stability {
namespace dde_cli {

namespace {

using sim_core::cli::Args;
using sim_core::cli::UsageError;
using sim_core::json::Json;
using sim_core::json::number;

const sim_core::Range kLevelRange = {0.0, 100.0, true, false};  // --levels (0, 100] [s]

int cmdMarginChart(const Args& a, std::ostream& out, std::ostream& err) {
  const std::vector<double> levels =
      a.has("levels") ? a.list("levels", 0, kLevelRange) : std::vector<double>{};
  const int threads = threadsFlag(a);
  const std::string outFile = a.get("out");
  const SystemFile sys = loadSystem(a);
  const ValueMap set = setFlags(a, sys);
  const AxisPair ax = axisFlags(a, sys, set, false);
  const std::string& delay = a.get("delay");
  for (const NamedAxis* n : {&ax.x, &ax.y})
    if (n->name == delay)
      throw UsageError("flags --delay and --" + n->flag + " both name '" + delay +
                       "': the margin is taken over the delay, the axes must be other names");
  const std::vector<int> terms = delayFlag(a, sys, cornerPoint(sys, set, ax));
  sim_core::cli::openOutput(outFile, "out");

  FamilyMarginChartOptions o;
  o.threads = threads;
  o.progress = ProgressEta(err, "margin-chart", "points");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<MarginPoint> pts =
      familyMarginChart(systemFamily(sys, set, ax), terms, ax.x.axis, ax.y.axis, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeOutFile([&] { writeMarginCsv(outFile, pts, ax.x.name, ax.y.name); });
  int rc = 0;
  if (a.has("png")) {
    std::string lv;
    for (double l : levels) {
      std::ostringstream t;
      t << std::setprecision(15) << l;  // as the levels were given
      lv += (lv.empty() ? "" : ",") + t.str();
    }
    std::vector<std::string> args = {
        "--csv",      outFile,   "--png",
        a.get("png"), "--title", "delay margin of " + delay + ", " + plotTitle(sys, set, ax)};
    if (!lv.empty()) args.insert(args.end(), {"--levels", lv});
    rc = plotScript("plot_margin.py", args, err);
  }
  if (a.flag("json")) {
    Json j = marginJson(pts, levels);
    j["seconds"] = number(secs);
    j["threads"] = threads;
    j["out"] = outFile;
    if (a.has("png")) j["png"] = a.get("png");
    j["delay"] = delay;
    addAxesJson(j, sys, set, ax);
    out << sim_core::json::text(j) << "\n";
  } else {
    err << "margin-chart: " << pts.size() << " points in " << secs << " s -> " << outFile << "\n";
  }
  return rc;
}

}  // namespace

sim_core::cli::Command marginChartCommand() {
  return {
      "margin-chart",
      "  dde_stability margin-chart --system F --delay NAME --x NAME=A:B:N --y NAME=A:B:N\n"
      "                             --out m.csv [--png m.png] [--levels t1,t2,...]\n"
      "                             [--set NAME=VALUE ...] [--threads T] [--json]\n"
      "the delay margin of the delay NAME (as delay-margin) over an N x N grid of two other\n"
      "parameters or delays [s] of the file (x and y different, not NAME, not given with --set;\n"
      "a delay axis > 0). CSV <x>,<y>,tau_margin,omega,delay_helps, x outermost (tau_margin 0:\n"
      "unstable without the delay, inf: stable for every value). --png draws the margin map\n"
      "with level lines at --levels (0 < t <= 100 [s]); --threads (default 2) shares the grid\n"
      "(progress with ETA on stderr). --json fields: points, stable_at_zero, stable_every_tau,\n"
      "largest_finite_margin, best_max_re_0, best_at, levels, delay_helps, seconds, threads,\n"
      "out, png, delay, x, y ({name, lo, hi, n}), values, system.\n",
      {"system", "delay", "x", "y", "out", "png", "levels", "set", "threads"},
      {"json"},
      {"system", "delay", "x", "y", "out"},
      cmdMarginChart,
      {"set"}};
}

}  // namespace dde_cli
}  // namespace delay_stability
