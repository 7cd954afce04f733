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
  bool selftest = false;             // --selftest: read the inputs with the servo limp, report
};

// The usage text (--help).
const char* programUsage();

// main(): parses argv with the suite's command-line layer (sim_core/cli.h: --flag VALUE or
// --flag=VALUE, --help; roslaunch's NAME:=VALUE arguments are ignored; a bad option is exit 2
// naming the flag and what is allowed) and runs the program.
int programMain(int argc, char** argv);

// Runs the program; returns its exit status (0, 1 for a runtime failure, 2 for bad options or
// configuration). Messages on stderr.
int runProgram(const ProgramOptions& o);

// The HALs this build has, e.g. "sim nifpga".
std::string availableHals();

}  // namespace rig_rt
