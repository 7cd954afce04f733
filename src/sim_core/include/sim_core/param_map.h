// Flat, validated parameter maps shared by every package of the suite.
//
// A vehicle file (YAML) or a node's private namespace is read into a ParamMap whose keys are the
// names of doc/interfaces.md; nested maps are flattened with '/' ("tyre/p_Cy1").
// Each parameter struct of the suite is filled from a ParamMap in one place with checkedParam(),
// which names the key, the value and the allowed range in its error.
#pragma once

#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim_core {

// Numeric parameters by key. Values that are not numbers are kept in `text` so that an error can
// say what was found instead.
struct ParamMap {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> text;

  bool has(const std::string& key) const { return numbers.count(key) > 0; }
};

// An allowed interval of a parameter; open or closed at either end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static Range nonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  static Range any() { return {}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }

  bool contains(double v) const;
  std::string describe() const;  // e.g. "(0, inf)" or "[-0.6, 0.6]"
};

// Error in one parameter; what() names the key, the value found and what is allowed.
class ParamError : public std::invalid_argument {
 public:
  ParamError(const std::string& key, const std::string& message)
      : std::invalid_argument(message), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Checks one value: finite and inside the range. Throws ParamError otherwise.
double checkValue(const std::string& key, double value, const Range& range);

// The value of a required key, checked. Throws ParamError when it is missing, not a number,
// not finite or out of range.
double checkedParam(const ParamMap& map, const std::string& key, const Range& range);

// The value of an optional key (fallback when absent), checked like checkedParam.
double checkedParam(const ParamMap& map, const std::string& key, const Range& range,
                    double fallback);

// The value of an optional whole-number key in [lo, hi] (fallback when absent). Throws
// ParamError when it is not a number, not whole or out of range.
int checkedInt(const ParamMap& map, const std::string& key, int lo, int hi, int fallback);

// The value of an optional text key that must be one of `allowed` (fallback when absent).
// Throws ParamError naming the allowed values when it is another text or a number.
std::string checkedChoice(const ParamMap& map, const std::string& key,
                          const std::vector<std::string>& allowed, const std::string& fallback);

// The value of an optional free-text key (host names, frame ids; fallback when absent). Throws
// ParamError when it is a number.
std::string textParam(const ParamMap& map, const std::string& key, const std::string& fallback);

}  // namespace sim_core
