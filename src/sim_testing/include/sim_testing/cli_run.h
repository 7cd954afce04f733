// A command-line tool's in-process entry point run as from a shell, for the tools' gtests.
// ROS-free (the standard library only): the ROS-free tests include it too.
//
//   sim_testing::CliRun r = sim_testing::runCli(runTrailerStability, "trailer_stability",
//                                               {"roots", "--params", file});
//   EXPECT_EQ(r.rc, 0) << r.err;
#pragma once

#include <functional>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace sim_testing {

struct CliRun {
  int rc = -1;      // the entry point's return value (the tool's exit status)
  std::string out;  // what it wrote to its out stream (stdout)
  std::string err;  // and to its err stream (stderr)
};

// int main-like(argc, argv, out, err), e.g. trailer_control::runTrailerStability.
using CliMain = std::function<int(int, char**, std::ostream&, std::ostream&)>;

// Calls `entry` with argv = {program, args...} (NUL-terminated, writable as a real argv).
inline CliRun runCli(const CliMain& entry, const std::string& program,
                     std::vector<std::string> args) {
  args.insert(args.begin(), program);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  std::ostringstream out, err;
  CliRun r;
  r.rc = entry(static_cast<int>(args.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

}  // namespace sim_testing
