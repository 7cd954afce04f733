#include "sim_core/param_file.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

namespace sim_core {

namespace {
void flatten(const YAML::Node& node, const std::string& prefix, ParamMap& out) {
  for (const auto& kv : node) {
    const std::string key = prefix + kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (v.IsMap()) {
      flatten(v, key + "/", out);
    } else if (v.IsScalar()) {
      const std::string s = v.Scalar();
      try {
        out.numbers[key] = v.as<double>();
      } catch (const YAML::Exception&) {
        if (s == "true" || s == "false") {
          out.numbers[key] = s == "true" ? 1.0 : 0.0;
        } else {
          out.text[key] = s;
        }
      }
    } else {
      out.text[key] = "<sequence or null>";
    }
  }
}
}  // namespace

ParamMap parseParamYaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ParamError("file", "parameter file '" + origin + "' is not valid YAML: " + e.what());
  }
  if (!root.IsMap()) {
    throw ParamError("file", "parameter file '" + origin +
                                 "' must be a YAML map with the keys at the top level");
  }
  ParamMap out;
  out.origin = origin;
  flatten(root, "", out);
  return out;
}

ParamMap loadParamFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParamError("file", "cannot read parameter file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseParamYaml(ss.str(), path);
}

}  // namespace sim_core
