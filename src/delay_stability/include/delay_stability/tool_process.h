// Running helper programs from the command-line tools: the plot scripts installed beside the
// tools (devel space: catkin's relays; install space: lib/<package>/), started with an argv list
// (no shell, no quoting), and child processes such as sbatch.
#pragma once

#include <string>
#include <vector>

namespace delay_stability {

// The running executable's own path (/proc/self/exe), or "" when it cannot be read.
std::string selfPath();

// The directory part of a path ("." when it has none).
std::string dirName(const std::string& path);

// A helper script of package `pkg` called `name`: the environment variable `env_override` when
// set and non-empty, else lib/<pkg>/<name> beside the running tool (<self dir>/../<pkg>/<name>),
// else lib/<pkg>/<name> under each entry of CMAKE_PREFIX_PATH. Throws std::runtime_error naming
// the places searched when none is readable.
std::string findToolScript(const std::string& pkg, const std::string& name,
                           const char* env_override);

// A data file of package `pkg` at `relpath` (for example "config/car_trailer_full.yaml"): under
// each ROS_PACKAGE_PATH entry (<entry>/<pkg>/<relpath>, the source tree or an install's share/),
// else under each CMAKE_PREFIX_PATH entry (<entry>/share/<pkg>/<relpath>). Throws
// std::runtime_error naming the places searched when none is readable.
std::string findPackageFile(const std::string& pkg, const std::string& relpath);

// Runs argv (argv[0] looked up on PATH). Its stdout goes into `captured` when given, else to our
// stderr (so a tool's --json stdout stays clean). Returns the exit status, or -1 when it could
// not be started or did not exit normally.
int runProcess(const std::vector<std::string>& argv, std::string* captured);

// runProcess of /usr/bin/python3 `script` args...
int runPython(const std::string& script, const std::vector<std::string>& args);

}  // namespace delay_stability
