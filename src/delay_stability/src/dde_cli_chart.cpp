// dde_stability chart: the rightmost root over a grid of any two parameters or delays of a system
// file (see dde_stability_cli.h; CSV and JSON as trailer_stability chart, with omega appended).
#include <chrono>

#include "delay_stability/dde_stability_cli.h"

namespace delay_stability {
namespace dde_cli {

namespace {

using sim_core::cli::Args;
using sim_core::json::Json;
using sim_core::json::number;

int cmdChart(const Args& a, std::ostream& out, std::ostream& err) {
  const int count = a.integer("count", 1, 1000, 6);
  const int threads = threadsFlag(a);
  const std::string outFile = a.get("out");
  const SystemFile sys = loadSystem(a);
  const ValueMap set = setFlags(a, sys);
  const AxisPair ax = axisFlags(a, sys, set, false);
  sim_core::cli::openOutput(outFile, "out");  // a bad --out fails before the work

  FamilyChartOptions o;
  o.threads = threads;
  o.progress = ProgressEta(err, "chart", "points");
  o.roots.count = count;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<FamilyChartCell> cells =
      familyChart(systemFamily(sys, set, ax), ax.x.axis, ax.y.axis, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeOutFile([&] { writeFamilyChartCsv(outFile, cells, ax.x.name, ax.y.name); });
  long stable = 0, unconverged = 0;
  for (const FamilyChartCell& c : cells) {
    stable += c.unstable_roots == 0 && c.max_re < 0;
    unconverged += !c.converged;
  }
  if (unconverged)
    err << "chart: warning: " << unconverged << " points did not converge (rightmostRoots)\n";
  int rc = 0;
  if (a.has("png")) {
    rc = plotScript("plot_dde_chart.py",
                    {"--csv", outFile, "--png", a.get("png"), "--title", plotTitle(sys, set, ax)},
                    err);
  }
  if (a.flag("json")) {
    Json j{
        {"points", cells.size()},  {"stable_points", stable}, {"unconverged_points", unconverged},
        {"seconds", number(secs)}, {"threads", threads},      {"out", outFile}};
    if (a.has("png")) j["png"] = a.get("png");
    addAxesJson(j, sys, set, ax);
    out << sim_core::json::text(j) << "\n";
  } else {
    err << "chart: " << cells.size() << " points (" << stable << " stable) in " << secs << " s -> "
        << outFile << "\n";
  }
  return rc;
}

}  // namespace

sim_core::cli::Command chartCommand() {
  return {
      "chart",
      "  dde_stability chart --system F --x NAME=A:B:N --y NAME=A:B:N --out c.csv [--png c.png]\n"
      "                      [--set NAME=VALUE ...] [--count K] [--threads T] [--json]\n"
      "the rightmost characteristic root over an N x N grid of two parameters or delays [s] of\n"
      "the file (x and y different, not given with --set; a delay axis > 0), the other values\n"
      "from the file and --set. CSV <x>,<y>,max_re,unstable_roots,omega, x outermost (omega\n"
      "[rad/s]: |Im| of the rightmost root; every unstable root counted, K (default 6) the first\n"
      "count asked). --png draws the stability chart (unstable-root count shaded). --threads\n"
      "(default 2) shares the grid; progress with ETA on stderr. --json fields: points,\n"
      "stable_points, unconverged_points, seconds, threads, out, png, x, y ({name, lo, hi, n}),\n"
      "values, system.\n",
      {"system", "x", "y", "out", "png", "set", "count", "threads"},
      {"json"},
      {"system", "x", "y", "out"},
      cmdChart,
      {"set"}};
}

}  // namespace dde_cli
}  // namespace delay_stability
