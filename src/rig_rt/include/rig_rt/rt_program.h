// The rig_rt program: options, configuration, the periodic loop (clock_nanosleep to absolute
// deadlines, non-blocking UDP, optional SCHED_FIFO / mlockall / CPU affinity), its jitter and
// round-trip statistics, and reporting. POSIX (Linux) and std only; main() is src/main.cpp.
#pragma once

#include <string>
#include <vector>

namespace rig_rt {

struct ProgramOptions {
  std::string hal;                   // "sim" or "nifpga"
  std::vector<std::string> configs;  // --config FILE, in order
  std::vector<std::string> sets;     // --set KEY=VALUE, in order (after the files)
  int rt_priority = 0;               // SCHED_FIFO priority, 0 = normal scheduling
  int cpu = -1;                      // pin to this CPU, -1 = any
  std::string port_file;             // write the bound UDP port here
  double duration = 0.0;             // stop after this many seconds, 0 = run until a signal
  bool help = false;
  bool selftest = false;  // --selftest: read the inputs with the servo limp, report
};

// Parses argv (arguments of the form name:=value, as roslaunch appends, are ignored). Throws
// std::invalid_argument naming the flag.
ProgramOptions parseOptions(int argc, char** argv);
const char* usage();

// Runs the program; returns its exit status (0, 1 for a runtime failure, 2 for bad options or
// configuration). Messages on stderr.
int runProgram(const ProgramOptions& o);

// The HALs this build has, e.g. "sim nifpga".
std::string availableHals();

}  // namespace rig_rt
