// dde_stability delay-margin: the largest value of one delay of a system file (the others fixed)
// below which the system stays stable (see dde_stability_cli.h; JSON as trailer_stability
// delay-margin).
#include <iomanip>

#include "delay_stability/dde_stability_cli.h"

namespace delay_stability {
namespace dde_cli {

namespace {

using sim_core::cli::Args;
using sim_core::json::Json;

int cmdDelayMargin(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const SystemFile sys = loadSystem(a);
  const ValueMap set = setFlags(a, sys);
  const SystemPoint p = sys.at(set);
  const std::vector<int> terms = delayFlag(a, sys, p);
  const FamilyMarginResult r = familyDelayMargin(p.dde, terms);
  if (a.flag("json")) {
    Json j = familyMarginJson(r);
    j["delay"] = a.get("delay");
    j["values"] = valuesJson(sys, p.values);
    j["system"] = sys.source();
    out << sim_core::json::text(j) << "\n";
    return 0;
  }
  out << std::setprecision(12);  // as trailer_stability delay-margin
  writeMarginLine(out, r.tau_margin, r.omega, r.method, r.max_re_0);
  return 0;
}

}  // namespace

sim_core::cli::Command delayMarginCommand() {
  return {
      "delay-margin",
      "  dde_stability delay-margin --system F --delay NAME [--set NAME=VALUE ...] [--json]\n"
      "the delay margin of the delay NAME of the file: the smallest value [s] at which a root\n"
      "crosses the imaginary axis (0 when unstable without it, null/inf when stable for every\n"
      "value), the other delays and parameters at the file's values and --set (a delay written as\n"
      "an expression of NAME keeps its value). --json fields: tau_margin, omega, method,\n"
      "crossing_omegas, crossings [{omega, tau}], max_re_0, stable_without_delay, delay_helps,\n"
      "delay, values, system.\n",
      {"system", "delay", "set"},
      {"json"},
      {"system", "delay"},
      cmdDelayMargin,
      {"set"}};
}

}  // namespace dde_cli
}  // namespace delay_stability
