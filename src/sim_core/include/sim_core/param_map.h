// Flat, validated parameter maps shared by every package of the suite.
//
// A vehicle file (YAML) or a node's private namespace is read into a ParamMap whose keys are the
// names of doc/interfaces.md; nested maps are flattened with '/' ("tyre/p_Cy1").
// Each parameter struct of the suite is filled from a ParamMap in one place with checkedParam(),
// which names the key, the value and the allowed range in its error.
//
// Unknown keys: every checked*() / textParam() / has() call records its key as known to the
// reader, present or not. Keys a reader leaves to another reader on purpose (the rest of a
// vehicle file, keys a node reads or sets through the parameter server itself, its
// dynamic_reconfigure keys) are recorded with declare() / declarePrefix(). When the reader has
// read everything, rejectUnknownKeys() throws a ParamError for any key of the map that no one
// recorded: a misspelt key is an error, with the nearest known key as a suggestion.
#pragma once

#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim_core {

// Numeric parameters by key. Values that are not numbers are kept in `text` so that an error can
// say what was found instead.
struct ParamMap {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> text;
  // Where the keys come from, for error messages: a node's namespace or a file name.
  std::string origin;

  // Whether `key` holds a number (records the key as known).
  bool has(const std::string& key) const {
    declare(key);
    return numbers.count(key) > 0;
  }

  // Records keys as known to the reader without reading them (read elsewhere, or ignored on
  // purpose). Const: it records what a reader asked for, not the parameters themselves.
  void declare(const std::string& key) const { known_.insert(key); }
  void declare(std::initializer_list<std::string> keys) const;
  void declare(const std::vector<std::string>& keys) const;
  // Records every key that starts with `prefix` ("fault/") as known: a subtree another reader
  // checks.
  void declarePrefix(const std::string& prefix) const { known_prefixes_.insert(prefix); }

  const std::set<std::string>& knownKeys() const { return known_; }
  const std::set<std::string>& knownPrefixes() const { return known_prefixes_; }
  bool isKnown(const std::string& key) const;
  // The keys of the map (numbers and text) that no one recorded, in alphabetical order.
  std::vector<std::string> unknownKeys() const;

 private:
  mutable std::set<std::string> known_;
  mutable std::set<std::string> known_prefixes_;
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

  bool contains(double v) const {
    if (v != v) return false;  // NaN
    const bool above_lo = lo_open ? v > lo : v >= lo;
    const bool below_hi = hi_open ? v < hi : v <= hi;
    return above_lo && below_hi;
  }
  // e.g. "(0, inf)" or "[-0.6, 0.6]" (10 significant digits)
  std::string describe() const {
    return std::string(lo_open ? "(" : "[") + describeNumber(lo) + ", " + describeNumber(hi) +
           (hi_open ? ")" : "]");
  }
  static std::string describeNumber(double v) {
    if (v == std::numeric_limits<double>::infinity()) return "inf";
    if (v == -std::numeric_limits<double>::infinity()) return "-inf";
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
  }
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

// Edit distance between a and b, ignoring case: insertions, deletions, substitutions and
// transpositions of two neighbouring characters count 1 each (optimal string alignment).
std::size_t keyDistance(const std::string& a, const std::string& b);

// The candidate nearest to `key` by keyDistance when it is reasonably close: at most
// max(1, length of key / 3) edits (1 for "dtt", 3 for "lockstepp"). Ties go to the
// alphabetically first. "" when none is that close.
std::string nearestKey(const std::string& key, const std::set<std::string>& candidates);

// Throws ParamError (key: the first unknown key) when the map holds keys that no reader recorded:
//   unknown parameter key 'lockstepp' in /trailer_plant (did you mean 'lockstep'?)
// or, with no close known key, "...; allowed: 'a', 'b', ..." (the known keys). Several unknown
// keys are reported in one message, separated by "; ". Call it once everything is read.
void rejectUnknownKeys(const ParamMap& map);

}  // namespace sim_core
