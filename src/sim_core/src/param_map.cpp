#include "sim_core/param_map.h"

#include <cmath>
#include <sstream>

namespace sim_core {

namespace {
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
}  // namespace

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above_lo = lo_open ? v > lo : v >= lo;
  const bool below_hi = hi_open ? v < hi : v <= hi;
  return above_lo && below_hi;
}

std::string Range::describe() const {
  return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
}

double checkValue(const std::string& key, double value, const Range& range) {
  if (!std::isfinite(value)) {
    throw ParamError(key, "parameter '" + key + "' = " + num(value) +
                              " is not a finite number; allowed: " + range.describe());
  }
  if (!range.contains(value)) {
    throw ParamError(key, "parameter '" + key + "' = " + num(value) +
                              " is out of range; allowed: " + range.describe());
  }
  return value;
}

double checkedParam(const ParamMap& map, const std::string& key, const Range& range) {
  const auto it = map.numbers.find(key);
  if (it == map.numbers.end()) {
    const auto t = map.text.find(key);
    if (t != map.text.end()) {
      throw ParamError(key, "parameter '" + key + "' = '" + t->second +
                                "' is not a number; allowed: " + range.describe());
    }
    throw ParamError(key, "parameter '" + key + "' is missing; allowed: " + range.describe());
  }
  return checkValue(key, it->second, range);
}

double checkedParam(const ParamMap& map, const std::string& key, const Range& range,
                    double fallback) {
  if (!map.has(key) && map.text.count(key) == 0) return checkValue(key, fallback, range);
  return checkedParam(map, key, range);
}

int checkedInt(const ParamMap& map, const std::string& key, int lo, int hi, int fallback) {
  const double v = checkedParam(map, key, Range::closed(lo, hi), fallback);
  if (v != std::floor(v)) {
    throw ParamError(key,
                     "parameter '" + key + "' = " + num(v) +
                         " is not a whole number; allowed: " + Range::closed(lo, hi).describe());
  }
  return static_cast<int>(v);
}

std::string checkedChoice(const ParamMap& map, const std::string& key,
                          const std::vector<std::string>& allowed, const std::string& fallback) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "'" : ", '") + a + "'";
  if (map.has(key)) {
    throw ParamError(key, "parameter '" + key + "' = " + num(map.numbers.at(key)) +
                              " is a number; allowed: " + list);
  }
  const auto it = map.text.find(key);
  if (it == map.text.end()) return fallback;
  for (const auto& a : allowed) {
    if (it->second == a) return a;
  }
  throw ParamError(
      key, "parameter '" + key + "' = '" + it->second + "' is not allowed; allowed: " + list);
}

std::string textParam(const ParamMap& map, const std::string& key, const std::string& fallback) {
  if (map.has(key)) {
    throw ParamError(key, "parameter '" + key + "' = " + num(map.numbers.at(key)) +
                              " is a number; allowed: a text");
  }
  const auto it = map.text.find(key);
  return it == map.text.end() ? fallback : it->second;
}

}  // namespace sim_core
