#include "rig_rt/config.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace rig_rt {

namespace {
std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::string unquote(const std::string& v) {
  if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front())
    return v.substr(1, v.size() - 2);
  return v;
}

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

std::string rangeMessage(const std::string& key, const std::string& value, double lo, double hi) {
  return "config key '" + key + "' = '" + value + "': allowed [" + fmt(lo) + ", " + fmt(hi) + "]";
}

void Config::loadFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError("config", "cannot read config file '" + path + "'");
  std::stringstream s;
  s << f.rdbuf();
  loadText(s.str(), path);
}

void Config::loadText(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    // A '#' starts a comment unless it is inside quotes (values are plain words here).
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty() || line == "---") continue;
    const std::size_t colon = line.find(':');
    const std::string where = origin + ":" + std::to_string(n);
    if (colon == std::string::npos || colon == 0)
      throw ConfigError("config", where + ": expected 'key: value', got '" + line + "'");
    const std::string key = trim(line.substr(0, colon));
    const std::string value = unquote(trim(line.substr(colon + 1)));
    if (key.find_first_of(" \t") != std::string::npos)
      throw ConfigError("config", where + ": key '" + key + "' has a space");
    if (value.empty())
      throw ConfigError(key, where + ": key '" + key +
                                 "' has no value (nested keys are not "
                                 "supported: the file is flat)");
    values_[key] = value;
  }
}

void Config::set(const std::string& a) {
  const std::size_t eq = a.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set", "--set expects KEY=VALUE, got '" + a + "'");
  values_[trim(a.substr(0, eq))] = trim(a.substr(eq + 1));
}

double Config::number(const std::string& key, double def, double lo, double hi) {
  used_.insert(key);
  const auto it = values_.find(key);
  if (it == values_.end()) return def;
  const std::string& s = it->second;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < lo || v > hi)
    throw ConfigError(key, rangeMessage(key, s, lo, hi));
  return v;
}

std::int64_t Config::integer(const std::string& key, std::int64_t def, std::int64_t lo,
                             std::int64_t hi) {
  const double v = number(key, static_cast<double>(def), -std::numeric_limits<double>::max(),
                          std::numeric_limits<double>::max());
  // The range in integers: "allowed [0, 9007199254740991]", not the double's 9.0072e+15.
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
    throw ConfigError(key, "config key '" + key + "' = '" + values_.at(key) + "': allowed [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "]");
  if (v != std::floor(v))
    throw ConfigError(key, "config key '" + key + "' = '" + values_.at(key) +
                               "': must be an integer in [" + std::to_string(lo) + ", " +
                               std::to_string(hi) + "]");
  return static_cast<std::int64_t>(v);
}

bool Config::flag(const std::string& key, bool def) {
  used_.insert(key);
  const auto it = values_.find(key);
  if (it == values_.end()) return def;
  const std::string& s = it->second;
  if (s == "1" || s == "true" || s == "True") return true;
  if (s == "0" || s == "false" || s == "False") return false;
  throw ConfigError(key, "config key '" + key + "' = '" + s + "': allowed 0/1 or true/false");
}

double Config::sign(const std::string& key, double def) {
  const double v = number(key, def, -1.0, 1.0);
  if (v != 1.0 && v != -1.0)
    throw ConfigError(key,
                      "config key '" + key + "' = '" + values_.at(key) + "': allowed +1 or -1");
  return v;
}

std::string Config::text(const std::string& key, const std::string& def) {
  used_.insert(key);
  const auto it = values_.find(key);
  return it == values_.end() ? def : it->second;
}

void Config::checkAllUsed() const {
  for (const auto& kv : values_) {
    if (!used_.count(kv.first))
      throw ConfigError(kv.first, "config key '" + kv.first +
                                      "' is not known (misspelt, or a key of another HAL)");
  }
}

}  // namespace rig_rt
