// The command-line kit of the suite's tools (trailer_stability, vsc_stability): a tool is a table
// of commands, each with its flags and a function. The kit parses
//   TOOL COMMAND [--flag VALUE | --flag=VALUE | --switch]...
// (values may start with '-', e.g. --speed -1), answers --help / -h (tool or command usage on
// stdout, exit 0), checks unknown, repeated and missing flags, and maps errors to exit codes:
// 2 for bad input (UsageError, sim_core::ParamError; the message names the flag or key), 1 for
// other failures.
#pragma once

#include <fstream>
#include <functional>
#include <map>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/grid_axis.h"

namespace delay_stability {
namespace cli {

enum ExitCode : int { kOk = 0, kFailed = 1, kBadInput = 2 };

// Bad command line: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  std::string command;
  std::map<std::string, std::string> values;  // flags with a value
  std::set<std::string> switches;             // flags without a value

  bool has(const std::string& flag) const { return values.count(flag) > 0; }
  bool flag(const std::string& sw) const { return switches.count(sw) > 0; }
  // The value of a flag; UsageError when it was not given.
  const std::string& get(const std::string& flag) const;

  // A finite number.
  double number(const std::string& flag) const;
  double numberOr(const std::string& flag, double fallback) const;
  // A finite number in [lo, hi] (fallback when absent); `allowed` describes the range.
  double numberIn(const std::string& flag, double fallback, double lo, double hi,
                  const std::string& allowed) const;
  // A whole number in [lo, hi] (fallback when absent).
  int integer(const std::string& flag, int lo, int hi, int fallback) const;
  // Comma-separated finite numbers; exactly n of them unless n == 0 (`what` names them).
  std::vector<double> list(const std::string& flag, std::size_t n,
                           const std::string& what = "") const;
  // A grid axis "A:B:N" (see grid_axis.h).
  GridAxis axis(const std::string& flag, const AxisRules& rules = {}) const;
};

struct Command {
  std::string name;
  std::string usage;                  // the command's usage lines
  std::vector<std::string> values;    // flags taking a value
  std::vector<std::string> switches;  // flags without a value
  std::vector<std::string> required;  // value flags that must be given
  std::function<int(const Args&, std::ostream& out, std::ostream& err)> run;
};

struct Tool {
  std::string name;
  std::string usage;  // the tool's usage (every command)
  std::vector<Command> commands;
  std::map<std::string, std::string> aliases;  // other spellings of a command
};

// Parses argv (argv[1] is the command) and runs the command. Never throws.
int runTool(const Tool& tool, int argc, char** argv, std::ostream& out, std::ostream& err);

// Calls f(); a sim_core::ParamError it throws becomes a UsageError naming `flag`.
void asFlag(const std::string& flag, const std::function<void()>& f);

// Opens `path` for writing; UsageError naming `flag` when it cannot.
std::ofstream openOutput(const std::string& path, const std::string& flag = "out");

}  // namespace cli
}  // namespace delay_stability
