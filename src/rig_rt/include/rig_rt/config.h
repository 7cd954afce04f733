// The rig_rt configuration: a flat `key: value` text file (a subset of YAML: one key per line,
// `#` starts a comment, values are numbers or plain words; files such as the vehicle files
// trailer_dynamics/config/*.yaml are valid). Later files and --set overrides win. Every reader
// marks the keys it takes, so a key nobody reads (a typo, or a key of another HAL) is an error.
// Errors name the key and what is allowed (ConfigError::key()). std only.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace rig_rt {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& key, const std::string& what)
      : std::runtime_error(what), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

class Config {
 public:
  // Adds the keys of a file (later keys win). Throws ConfigError (key "config") when the file
  // cannot be read or a line is not `key: value`.
  void loadFile(const std::string& path);
  // Adds the keys of `key: value` text; `origin` names it in errors.
  void loadText(const std::string& text, const std::string& origin);
  // `key=value` (the command line's --set).
  void set(const std::string& assignment);
  void setValue(const std::string& key, const std::string& value) { values_[key] = value; }

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  // A finite number in [lo, hi] (or the default when missing). Throws ConfigError naming the key.
  double number(const std::string& key, double def, double lo, double hi);
  // An integer in [lo, hi]; 64 bits on every ABI (long has 32 on the ARM cRIO's), exact up to
  // 2^53 (the value is read as a double).
  std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi);
  // 0/1, true/false.
  bool flag(const std::string& key, bool def);
  // +1 or -1.
  double sign(const std::string& key, double def);
  std::string text(const std::string& key, const std::string& def);

  // Throws ConfigError for the first key no reader took.
  void checkAllUsed() const;
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> used_;
};

// "parameter 'key' = value: allowed [lo, hi]" style message.
std::string rangeMessage(const std::string& key, const std::string& value, double lo, double hi);

}  // namespace rig_rt
