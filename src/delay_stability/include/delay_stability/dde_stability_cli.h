// The dde_stability command-line tool (rosrun delay_stability dde_stability): delay-stability
// analysis of any system written as a YAML system file (system_file.h). tools/dde_stability.cpp
// is its main; the gtests call runDdeStability in-process. Contract: doc/interfaces.md.
//
//   dde_stability roots        --system F [--set NAME=VALUE ...] [--count K] [--json]
//   dde_stability chart        --system F --x NAME=A:B:N --y NAME=A:B:N --out c.csv [--png c.png]
//   dde_stability boundary     --system F --x NAME=A:B --y NAME=A:B --out b.csv [--png b.png]
//   dde_stability delay-margin --system F --delay NAME [--json]
//   dde_stability margin-chart --system F --delay NAME --x NAME=A:B:N --y NAME=A:B:N --out m.csv
//   (all with [--set NAME=VALUE ...]; the grids with [--threads T] and [--json])
//
// Each command is a function in its own file (src/dde_cli_<command>.cpp) returning its
// sim_core::cli::Command; the tool's table (src/dde_stability_cli.cpp) lists them. A command is
// added by declaring its function here and pushing it into the table. Exit status 0 on success,
// 2 on bad arguments or a bad system file (the message names the flag, or the key and line of
// the file), 1 on other failures. --json prints exactly one JSON object on `out`; progress and
// logs go to `err`.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "delay_stability/grid_axis.h"
#include "delay_stability/multi_delay_analysis.h"
#include "delay_stability/system_file.h"
#include "sim_core/cli.h"
#include "sim_core/json.h"

namespace delay_stability {

int runDdeStability(int argc, char** argv, std::ostream& out, std::ostream& err);

namespace dde_cli {

// The helpers every command shares (src/dde_stability_cli.cpp).

// --system F, loaded (SystemFileError on a bad file: exit 2 through runDdeStability).
SystemFile loadSystem(const sim_core::cli::Args& a);

// The repeatable --set NAME=VALUE as overrides (UsageError naming the flag for a bad item, a
// name given twice or, with the system's known names, an unknown name).
ValueMap setFlags(const sim_core::cli::Args& a, const SystemFile& sys);

// The values used of every parameter and delay, {"NAME": value, ...} in file order.
sim_core::json::Json valuesJson(const SystemFile& sys, const ValueMap& values);

// An axis of a chart or boundary: --x / --y NAME=A:B:N, NAME a parameter or a delay of the file.
struct NamedAxis {
  std::string flag;  // "x" or "y"
  std::string name;  // the parameter or delay
  GridAxis axis;
  bool is_delay = false;  // NAME is a delay of the file (its values must be > 0 [s])
};

// --x and --y as NAME=A:B:N (window: NAME=A:B, or A:B:N with N ignored, and A < B). UsageError
// naming the flag for bad syntax, an unknown name (listing the parameters and delays), x == y,
// an axis name also given with --set, and a delay axis reaching 0 or below.
struct AxisPair {
  NamedAxis x, y;
};
AxisPair axisFlags(const sim_core::cli::Args& a, const SystemFile& sys, const ValueMap& set,
                   bool window);

// The system at (x, y): the file at the --set values with the two axis names overridden
// (SystemFile::at; safe from several threads). `sys` must outlive the family.
DdeFamily systemFamily(const SystemFile& sys, const ValueMap& set, const AxisPair& ax);

// Runs write() (a CSV writer of boundary_io.h or multi_delay_analysis.h); the std::runtime_error
// it throws when the file cannot be written becomes a UsageError naming --out.
void writeOutFile(const std::function<void()>& write);

// --threads T in [1, 64] (default 2, as the vehicle tools).
int threadsFlag(const sim_core::cli::Args& a);

// --delay NAME: the indices of the terms of `p` with that delay. UsageError naming the flag
// when NAME is not a delay of the file (listing them) or enters no term.
std::vector<int> delayFlag(const sim_core::cli::Args& a, const SystemFile& sys,
                           const SystemPoint& p);

// Runs a plot script of delay_stability (findToolScript, override DDE_STABILITY_PLOT for
// plot_dde_chart.py, TRAILER_MARGIN_PLOT for plot_margin.py as the vehicle tools) with args.
// 0, or 1 with the message on `err` when the script is missing or fails.
int plotScript(const std::string& script, const std::vector<std::string>& args, std::ostream& err);

// The system at the grid's first point (both axes at their lower ends, the rest from --set).
SystemPoint cornerPoint(const SystemFile& sys, const ValueMap& set, const AxisPair& ax);

// The plot title: the system file and the values of the names not on an axis.
std::string plotTitle(const SystemFile& sys, const ValueMap& set, const AxisPair& ax);

// The JSON members every grid command adds: "x" and "y" {name, lo, hi, n} (a window: {name, lo,
// hi} and "window" {<x>: [lo, hi], <y>: [lo, hi]} as trailer_stability boundary), "values" (the
// file's values with --set, the axes at their lower ends), "system".
void addAxesJson(sim_core::json::Json& j, const SystemFile& sys, const ValueMap& set,
                 const AxisPair& ax, bool window = false);

// The commands (one file each).
sim_core::cli::Command rootsCommand();        // src/dde_cli_roots.cpp
sim_core::cli::Command chartCommand();        // src/dde_cli_chart.cpp
sim_core::cli::Command boundaryCommand();     // src/dde_cli_boundary.cpp
sim_core::cli::Command delayMarginCommand();  // src/dde_cli_delay_margin.cpp
sim_core::cli::Command marginChartCommand();  // src/dde_cli_margin_chart.cpp

}  // namespace dde_cli
}  // namespace delay_stability
