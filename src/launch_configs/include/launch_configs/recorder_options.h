// Command line of the lossless recorder (core, no ROS): the subset of `rosbag record` that the
// launch files use, (-O NAME | -o PREFIX) TOPIC [TOPIC ...].
#pragma once

#include <ctime>
#include <string>
#include <vector>

namespace launch_configs {

struct RecorderOptions {
  std::string bag;                  // path of the bag to write (ends in .bag)
  std::vector<std::string> topics;  // as given, duplicates removed (relative names resolve in
                                    // the node's namespace)
};

// Parses the arguments after the program name (ROS remappings already removed). -O NAME writes
// NAME (".bag" appended if missing); -o PREFIX writes PREFIX_YYYY-MM-DD-HH-MM-SS.bag at `now`
// (local time), as rosbag record names it. Throws std::invalid_argument naming what is wrong and
// what is allowed.
RecorderOptions parseRecorderArgs(const std::vector<std::string>& args, std::time_t now);

// True for a ROS graph name a recorder can subscribe: [~/]?name(/name)* with names of letters,
// digits and '_' that start with a letter (or '_' after the first).
bool validTopicName(const std::string& name);

extern const char* const kRecorderUsage;

}  // namespace launch_configs
