// The dde_stability tool's table and the helpers its commands share (see dde_stability_cli.h).
#include "delay_stability/dde_stability_cli.h"

#include <set>
#include <vector>

namespace delay_stability {
namespace dde_cli {

using sim_core::cli::Args;
using sim_core::cli::UsageError;

SystemFile loadSystem(const Args& a) { return SystemFile::load(a.get("system")); }

ValueMap setFlags(const Args& a, const SystemFile& sys) {
  std::vector<std::string> known = sys.parameters();
  known.insert(known.end(), sys.delays().begin(), sys.delays().end());
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  ValueMap v;
  for (const std::string& item : a.all("set")) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("flag --set = '" + item + "': expected NAME=VALUE (NAME one of " +
                       (list.empty() ? "(none)" : list) + ")");
    const std::string name = item.substr(0, eq);
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw UsageError("flag --set = '" + item + "': unknown name '" + name +
                       "'; parameters and delays of " + sys.source() + ": " +
                       (list.empty() ? "(none)" : list));
    if (v.count(name)) throw UsageError("flag --set: '" + name + "' is given twice");
    v[name] = sim_core::cli::checkedNumber("set", item.substr(eq + 1), sim_core::Range::any());
  }
  return v;
}

sim_core::json::Json valuesJson(const SystemFile& sys, const ValueMap& values) {
  sim_core::json::Json j = sim_core::json::Json::object();
  for (const auto& p : sys.parameters()) j[p] = sim_core::json::number(values.at(p));
  for (const auto& d : sys.delays()) j[d] = sim_core::json::number(values.at(d));
  return j;
}

}  // namespace dde_cli

namespace {

const char* kUsage =
    "usage:\n"
    "  dde_stability roots --system F [--set NAME=VALUE ...] [--count K] [--json]\n"
    "F is a system file (YAML: states, parameters, delays, A0 and A, or rhs; see the\n"
    "delay_stability README); --set overrides a parameter or a delay [s] of the file.\n"
    "--help (-h) prints this; COMMAND --help the command's usage.\n";

// A bad system file is bad input (exit 2), with the file's own message (key and line).
sim_core::cli::Command guardedFile(sim_core::cli::Command c) {
  auto run = c.run;
  c.run = [run](const sim_core::cli::Args& a, std::ostream& out, std::ostream& err) {
    try {
      return run(a, out, err);
    } catch (const SystemFileError& e) {
      err << "dde_stability: " << e.what() << "\n";
      return static_cast<int>(sim_core::cli::kBadInput);
    }
  };
  return c;
}

const sim_core::cli::Tool& tool() {
  static const sim_core::cli::Tool t = [] {
    sim_core::cli::Tool t;
    t.name = "dde_stability";
    t.usage = kUsage;
    for (const auto& c : {dde_cli::rootsCommand()}) t.commands.push_back(guardedFile(c));
    return t;
  }();
  return t;
}

}  // namespace

int runDdeStability(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return sim_core::cli::runTool(tool(), argc, argv, out, err);
}

}  // namespace delay_stability
