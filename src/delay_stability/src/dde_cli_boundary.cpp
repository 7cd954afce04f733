// dde_stability boundary: the exact D-subdivision curves (static and Hopf) of a system file in
// any two parameters or delays (see dde_stability_cli.h; CSV and JSON as trailer_stability
// boundary, without the regions).
#include <chrono>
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

std::string range(double lo, double hi) {
  std::ostringstream t;
  t.precision(17);
  t << lo << "," << hi;
  return t.str();
}

int cmdBoundary(const Args& a, std::ostream& out, std::ostream& err) {
  const int threads = threadsFlag(a);
  const std::string outFile = a.get("out");
  const SystemFile sys = loadSystem(a);
  const ValueMap set = setFlags(a, sys);
  const AxisPair ax = axisFlags(a, sys, set, true);
  sim_core::cli::openOutput(outFile, "out");

  const GainWindow w{ax.x.axis.lo, ax.x.axis.hi, ax.y.axis.lo, ax.y.axis.hi};
  FamilyBoundaryOptions o;
  o.x_is_delay = ax.x.is_delay;
  o.y_is_delay = ax.y.is_delay;
  o.threads = threads;
  o.progress = ProgressEta(err, "boundary (seed scan)", "points");
  FamilyBoundaryStats st;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<BoundaryCurve> curves;
  try {
    curves = familyBoundary(systemFamily(sys, set, ax), w, o, &st);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("boundary: ") + e.what());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeOutFile([&] { writeBoundaryCsv(outFile, curves, ax.x.name, ax.y.name); });
  int rc = 0;
  if (a.has("png")) {
    rc =
        plotScript("plot_dde_chart.py",
                   {"--boundary", outFile, "--png", a.get("png"), "--xlim=" + range(w.x_lo, w.x_hi),
                    "--ylim=" + range(w.y_lo, w.y_hi), "--title", plotTitle(sys, set, ax)},
                   err);
  }
  if (a.flag("json")) {
    Json j = boundaryJson(curves, {});
    j["curves_static"] = st.curves_static;
    j["curves_hopf"] = st.curves_hopf;
    j["copies"] = st.copies;
    j["seeds_static"] = st.seeds_static;
    j["seeds_hopf"] = st.seeds_hopf;
    j["rejected_points"] = st.rejected_points;
    j["static_identically_zero"] = st.static_identically_zero;
    j["omega_max"] = number(st.omega_max);
    j["evaluations"] = st.evaluations;
    j["seconds"] = number(secs);
    j["threads"] = threads;
    j["out"] = outFile;
    if (a.has("png")) j["png"] = a.get("png");
    addAxesJson(j, sys, set, ax, true);
    out << sim_core::json::text(j) << "\n";
  } else {
    long pts = 0;
    for (const auto& c : curves) pts += static_cast<long>(c.points.size());
    err << "boundary: " << curves.size() << " curves (" << st.curves_static << " static, "
        << st.curves_hopf << " Hopf, " << st.copies << " copies), " << pts << " points in " << secs
        << " s -> " << outFile << "\n";
  }
  return rc;
}

}  // namespace

sim_core::cli::Command boundaryCommand() {
  return {
      "boundary",
      "  dde_stability boundary --system F --x NAME=A:B --y NAME=A:B --out b.csv [--png b.png]\n"
      "                         [--set NAME=VALUE ...] [--threads T] [--json]\n"
      "the exact D-subdivision curves in the window A < B of two parameters or delays [s] of\n"
      "the file (x and y different, not given with --set; a delay axis > 0): the static branch\n"
      "D(0) = 0 and the Hopf branches D(i omega) = 0, traced by continuation from a coarse scan,\n"
      "with the copies at tau + 2 pi k / omega of a delay axis. CSV curve,kind,omega,<x>,<y>\n"
      "(kind static or hopf, omega [rad/s]). --png draws the curves; --threads (default 2)\n"
      "shares the seed scan (progress with ETA on stderr). --json fields: curves, point_count,\n"
      "points, regions (empty), curves_static, curves_hopf, copies, seeds_static, seeds_hopf,\n"
      "rejected_points, static_identically_zero, omega_max, evaluations, seconds, threads, out,\n"
      "png, x, y ({name, lo, hi}), window, values, system.\n",
      {"system", "x", "y", "out", "png", "set", "threads"},
      {"json"},
      {"system", "x", "y", "out"},
      cmdBoundary,
      {"set"}};
}

}  // namespace dde_cli
}  // namespace delay_stability
