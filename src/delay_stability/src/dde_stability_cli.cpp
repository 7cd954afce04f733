// The dde_stability tool's table and the helpers its commands share (see dde_stability_cli.h).
#include "delay_stability/dde_stability_cli.h"

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "delay_stability/cli.h"
#include "delay_stability/tool_process.h"

namespace delay_stability {
namespace dde_cli {

using sim_core::cli::Args;
using sim_core::cli::UsageError;

using sim_core::json::Json;
using sim_core::json::number;

SystemFile loadSystem(const Args& a) { return SystemFile::load(a.get("system")); }

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& k : names) list += (list.empty() ? "" : ", ") + k;
  return list.empty() ? "(none)" : list;
}

std::vector<std::string> knownNames(const SystemFile& sys) {
  std::vector<std::string> known = sys.parameters();
  known.insert(known.end(), sys.delays().begin(), sys.delays().end());
  return known;
}

bool isDelay(const SystemFile& sys, const std::string& name) {
  return std::find(sys.delays().begin(), sys.delays().end(), name) != sys.delays().end();
}

// --flag NAME=A:B:N (or NAME=A:B for a window).
NamedAxis namedAxis(const Args& a, const std::string& flag, const SystemFile& sys, bool window) {
  const std::string& t = a.get(flag);
  const std::string what = window ? "NAME=A:B" : "NAME=A:B:N";
  const std::size_t eq = t.find('=');
  const std::vector<std::string> known = knownNames(sys);
  if (eq == std::string::npos || eq == 0)
    throw UsageError("flag --" + flag + " = '" + t + "': expected " + what + " (NAME one of " +
                     joined(known) + ")");
  NamedAxis ax;
  ax.flag = flag;
  ax.name = t.substr(0, eq);
  if (std::find(known.begin(), known.end(), ax.name) == known.end())
    throw UsageError("flag --" + flag + " = '" + t + "': unknown name '" + ax.name +
                     "'; parameters and delays of " + sys.source() + ": " + joined(known));
  ax.is_delay = isDelay(sys, ax.name);
  AxisRules rules;
  rules.increasing = true;
  rules.n_optional = window;
  const std::string range = t.substr(eq + 1);
  try {
    ax.axis = parseAxis(range, flag, rules);
  } catch (const sim_core::ParamError& e) {
    throw UsageError("flag --" + flag + " = '" + t + "': " + e.what());
  }
  if (window && !(ax.axis.hi > ax.axis.lo))
    throw UsageError("flag --" + flag + " = '" + t + "': the window is empty, it needs A < B");
  if (ax.is_delay && !(std::min(ax.axis.lo, ax.axis.hi) > 0.0))
    throw UsageError("flag --" + flag + " = '" + t + "': " + ax.name +
                     " is a delay, its values must be > 0 [s] (A > 0)");
  return ax;
}

}  // namespace

AxisPair axisFlags(const Args& a, const SystemFile& sys, const ValueMap& set, bool window) {
  AxisPair p{namedAxis(a, "x", sys, window), namedAxis(a, "y", sys, window)};
  if (p.x.name == p.y.name)
    throw UsageError("flags --x and --y both name '" + p.x.name +
                     "': the two axes must be different parameters or delays");
  for (const NamedAxis* ax : {&p.x, &p.y})
    if (set.count(ax->name))
      throw UsageError("flag --set: '" + ax->name + "' is the axis of --" + ax->flag +
                       "; give it on one of them");
  return p;
}

DdeFamily systemFamily(const SystemFile& sys, const ValueMap& set, const AxisPair& ax) {
  const SystemFile* s = &sys;
  const std::string xn = ax.x.name, yn = ax.y.name;
  return [s, set, xn, yn](double x, double y) {
    ValueMap v = set;
    v[xn] = x;
    v[yn] = y;
    return s->at(v).dde;
  };
}

void writeOutFile(const std::function<void()>& write) {
  try {
    write();
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("flag --out: ") + e.what());
  }
}

int threadsFlag(const Args& a) { return a.integer("threads", 1, 64, 2); }

std::vector<int> delayFlag(const Args& a, const SystemFile& sys, const SystemPoint& p) {
  const std::string& name = a.get("delay");
  if (!isDelay(sys, name))
    throw UsageError("flag --delay = '" + name + "': not a delay of " + sys.source() +
                     "; its delays: " + joined(sys.delays()));
  std::vector<int> terms;
  for (std::size_t i = 0; i < p.term_delay.size(); ++i)
    if (p.term_delay[i] == name) terms.push_back(static_cast<int>(i));
  if (terms.empty())
    throw UsageError("flag --delay = '" + name + "': no delayed term of " + sys.source() +
                     " has this delay (its A matrix is missing or zero)");
  return terms;
}

int plotScript(const std::string& script, const std::vector<std::string>& args, std::ostream& err) {
  const char* env = script == "plot_margin.py" ? "TRAILER_MARGIN_PLOT" : "DDE_STABILITY_PLOT";
  try {
    const std::string path = findToolScript("delay_stability", script, env);
    if (runPython(path, args) != 0) {
      err << "dde_stability: the plot script failed (" << path << ")\n";
      return 1;
    }
  } catch (const std::runtime_error& e) {
    err << "dde_stability: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

SystemPoint cornerPoint(const SystemFile& sys, const ValueMap& set, const AxisPair& ax) {
  ValueMap v = set;
  v[ax.x.name] = ax.x.axis.lo;
  v[ax.y.name] = ax.y.axis.lo;
  return sys.at(v);
}

std::string plotTitle(const SystemFile& sys, const ValueMap& set, const AxisPair& ax) {
  const ValueMap values = cornerPoint(sys, set, ax).values;
  std::ostringstream t;
  t.precision(6);
  t << sys.source().substr(sys.source().find_last_of('/') + 1);
  std::string sep = ": ";
  for (const auto& name : knownNames(sys)) {
    if (name == ax.x.name || name == ax.y.name || !values.count(name)) continue;
    t << sep << name << " = " << values.at(name);
    sep = ", ";
  }
  return t.str();
}

void addAxesJson(Json& j, const SystemFile& sys, const ValueMap& set, const AxisPair& ax,
                 bool window) {
  Json win = Json::object();
  for (const NamedAxis* a : {&ax.x, &ax.y}) {
    j[a->flag] = Json{{"name", a->name}, {"lo", number(a->axis.lo)}, {"hi", number(a->axis.hi)}};
    if (!window) j[a->flag]["n"] = a->axis.n;
    win[a->name] = Json::array({number(a->axis.lo), number(a->axis.hi)});
  }
  if (window) j["window"] = win;
  j["values"] = valuesJson(sys, cornerPoint(sys, set, ax).values);
  j["system"] = sys.source();
}

ValueMap setFlags(const Args& a, const SystemFile& sys) {
  const std::vector<std::string> known = knownNames(sys);
  const std::string list = joined(known);
  ValueMap v;
  for (const std::string& item : a.all("set")) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("flag --set = '" + item + "': expected NAME=VALUE (NAME one of " + list +
                       ")");
    const std::string name = item.substr(0, eq);
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw UsageError("flag --set = '" + item + "': unknown name '" + name +
                       "'; parameters and delays of " + sys.source() + ": " + list);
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
    "  dde_stability roots        --system F [--set NAME=VALUE ...] [--count K] [--json]\n"
    "  dde_stability chart        --system F --x NAME=A:B:N --y NAME=A:B:N --out c.csv\n"
    "                             [--png c.png] [--set ...] [--count K] [--threads T] [--json]\n"
    "  dde_stability boundary     --system F --x NAME=A:B --y NAME=A:B --out b.csv\n"
    "                             [--png b.png] [--set ...] [--threads T] [--json]\n"
    "  dde_stability delay-margin --system F --delay NAME [--set ...] [--json]\n"
    "  dde_stability margin-chart --system F --delay NAME --x NAME=A:B:N --y NAME=A:B:N\n"
    "                             --out m.csv [--png m.png] [--levels t1,t2,...] [--set ...]\n"
    "                             [--threads T] [--json]\n"
    "F is a system file (YAML: states, parameters, delays, A0 and A, or rhs; see the\n"
    "delay_stability README); --set overrides a parameter or a delay [s] of the file;\n"
    "--x/--y name two different parameters or delays of the file (not given with --set).\n"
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
    for (const auto& c :
         {dde_cli::rootsCommand(), dde_cli::chartCommand(), dde_cli::boundaryCommand(),
          dde_cli::delayMarginCommand(), dde_cli::marginChartCommand()})
      t.commands.push_back(guardedFile(c));
    return t;
  }();
  return t;
}

}  // namespace

int runDdeStability(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return sim_core::cli::runTool(tool(), argc, argv, out, err);
}

}  // namespace delay_stability
