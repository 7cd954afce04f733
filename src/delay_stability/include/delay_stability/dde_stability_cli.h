// The dde_stability command-line tool (rosrun delay_stability dde_stability): delay-stability
// analysis of any system written as a YAML system file (system_file.h). tools/dde_stability.cpp
// is its main; the gtests call runDdeStability in-process. Contract: doc/interfaces.md.
//
//   dde_stability roots --system F [--set NAME=VALUE ...] [--count K] [--json]
//
// Each command is a function in its own file (src/dde_cli_<command>.cpp) returning its
// sim_core::cli::Command; the tool's table (src/dde_stability_cli.cpp) lists them. A command is
// added by declaring its function here and pushing it into the table. Exit status 0 on success,
// 2 on bad arguments or a bad system file (the message names the flag, or the key and line of
// the file), 1 on other failures. --json prints exactly one JSON object on `out`; progress and
// logs go to `err`.
#pragma once

#include <ostream>
#include <string>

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

// The commands (one file each).
sim_core::cli::Command rootsCommand();  // src/dde_cli_roots.cpp

}  // namespace dde_cli
}  // namespace delay_stability
