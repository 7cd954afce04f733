#include "sim_core/param_map.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace sim_core {

namespace {
std::string num(double v) { return Range::describeNumber(v); }
}  // namespace

void ParamMap::declare(std::initializer_list<std::string> keys) const {
  known_.insert(keys.begin(), keys.end());
}

void ParamMap::declare(const std::vector<std::string>& keys) const {
  known_.insert(keys.begin(), keys.end());
}

bool ParamMap::isKnown(const std::string& key) const {
  if (known_.count(key)) return true;
  for (const auto& p : known_prefixes_) {
    if (key.compare(0, p.size(), p) == 0) return true;
  }
  return false;
}

std::vector<std::string> ParamMap::unknownKeys() const {
  std::set<std::string> out;
  for (const auto& kv : numbers) {
    if (!isKnown(kv.first)) out.insert(kv.first);
  }
  for (const auto& kv : text) {
    if (!isKnown(kv.first)) out.insert(kv.first);
  }
  return {out.begin(), out.end()};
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
  map.declare(key);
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
  map.declare(key);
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
  map.declare(key);
  if (map.has(key)) {
    throw ParamError(key, "parameter '" + key + "' = " + num(map.numbers.at(key)) +
                              " is a number; allowed: a text");
  }
  const auto it = map.text.find(key);
  return it == map.text.end() ? fallback : it->second;
}

std::size_t keyDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  auto same = [&](std::size_t i, std::size_t j) {
    return std::tolower(static_cast<unsigned char>(a[i])) ==
           std::tolower(static_cast<unsigned char>(b[j]));
  };
  // d[i][j]: distance between the first i characters of a and the first j of b.
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same(i - 1, j - 1) ? 0 : 1)});
      if (i > 1 && j > 1 && same(i - 1, j - 2) && same(i - 2, j - 1))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string nearestKey(const std::string& key, const std::set<std::string>& candidates) {
  const std::size_t allowed = std::max<std::size_t>(1, key.size() / 3);
  std::string best;
  std::size_t best_d = allowed + 1;
  for (const auto& c : candidates) {  // alphabetical: the first of equally near ones stays
    const std::size_t d = keyDistance(key, c);
    if (d < best_d) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

void rejectUnknownKeys(const ParamMap& map) {
  const std::vector<std::string> unknown = map.unknownKeys();
  if (unknown.empty()) return;
  const std::string where = map.origin.empty() ? "the parameters" : map.origin;
  std::string message;
  for (const auto& key : unknown) {
    if (!message.empty()) message += "; ";
    message += "unknown parameter key '" + key + "' in " + where;
    const std::string near = nearestKey(key, map.knownKeys());
    if (!near.empty()) {
      message += " (did you mean '" + near + "'?)";
      continue;
    }
    std::vector<std::string> keys(map.knownKeys().begin(), map.knownKeys().end());
    std::stable_sort(keys.begin(), keys.end(), [](const std::string& a, const std::string& b) {
      return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(),
                                          [](char x, char y) {
                                            return std::tolower(static_cast<unsigned char>(x)) <
                                                   std::tolower(static_cast<unsigned char>(y));
                                          });
    });
    std::string list;
    for (const auto& k : keys) list += (list.empty() ? "'" : ", '") + k + "'";
    for (const auto& p : map.knownPrefixes()) list += (list.empty() ? "'" : ", '") + p + "...'";
    message += "; allowed: " + (list.empty() ? std::string("none") : list);
  }
  throw ParamError(unknown.front(), message);
}

}  // namespace sim_core
