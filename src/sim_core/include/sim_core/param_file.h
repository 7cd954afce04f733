// Reading vehicle parameter files (YAML, keys at the top level, nested maps flattened with '/').
// Used by the command-line tools; nodes get the same file through rosparam.
#pragma once

#include <string>

#include "sim_core/param_map.h"

namespace sim_core {

// Reads `path`. Throws ParamError (key "file") when it cannot be read or parsed.
ParamMap loadParamFile(const std::string& path);

// Parses YAML text (for tests and strings from the parameter server).
ParamMap parseParamYaml(const std::string& text, const std::string& origin = "<string>");

}  // namespace sim_core
