// dde_stability roots: the rightmost characteristic roots of a system file at one set of values
// (see dde_stability_cli.h; JSON fields as trailer_stability roots).
#include <iomanip>

#include "delay_stability/dde_stability_cli.h"
#include "delay_stability/multi_delay_dde.h"

namespace delay_stability {
namespace dde_cli {

namespace {

using sim_core::cli::Args;
using sim_core::json::Json;
using sim_core::json::number;

int cmdRoots(const Args& a, std::ostream& out, std::ostream& /*err*/) {
  const int count = a.integer("count", 1, 1000, 6);
  const SystemFile sys = loadSystem(a);
  const ValueMap set = setFlags(a, sys);
  const SystemPoint p = sys.at(set);
  MultiDelayOptions o;
  o.count = count;
  const MultiDelayResult r = rightmostRoots(p.dde, o);
  const bool stable = r.max_re < 0.0 && r.unstable == 0;
  if (a.flag("json")) {
    Json j{{"roots", sim_core::json::roots(r.roots)},
           {"max_re", number(r.max_re)},
           {"stable", stable},
           {"unstable_roots", r.unstable},
           {"converged", r.converged},
           {"nodes", r.nodes_used},
           {"residual", number(r.residual)}};
    if (sys.nonlinear()) {
      Json e = Json::array();
      for (Eigen::Index i = 0; i < p.equilibrium.size(); ++i) e.push_back(number(p.equilibrium(i)));
      j["equilibrium"] = e;
    }
    j["values"] = valuesJson(sys, p.values);
    j["system"] = sys.source();
    out << sim_core::json::text(j) << "\n";
    return 0;
  }
  out << std::setprecision(12);
  for (const auto& z : r.roots)
    out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i\n";
  out << "max_re " << r.max_re << " (" << (stable ? "stable" : "unstable") << ", " << r.unstable
      << " unstable roots; " << (r.converged ? "converged" : "NOT converged") << ", N "
      << r.nodes_used << ", residual " << r.residual << ")\n";
  if (sys.nonlinear()) {
    out << "equilibrium";
    for (Eigen::Index i = 0; i < p.equilibrium.size(); ++i) out << " " << p.equilibrium(i);
    out << "\n";
  }
  return 0;
}

}  // namespace

sim_core::cli::Command rootsCommand() {
  return {
      "roots",
      "  dde_stability roots --system F [--set NAME=VALUE ...] [--count K] [--json]\n"
      "prints the rightmost K (default 6) characteristic roots of the system at the file's\n"
      "values, with --set NAME=VALUE (repeatable) overriding a parameter or a delay [s];\n"
      "nonlinear systems are linearised at their equilibrium. --json fields: roots [{re, im}],\n"
      "max_re, stable, unstable_roots, converged, nodes, residual, equilibrium (nonlinear),\n"
      "values, system.\n",
      {"system", "set", "count"},
      {"json"},
      {"system"},
      cmdRoots,
      {"set"}};
}

}  // namespace dde_cli
}  // namespace delay_stability
