// The JSON writer of the command-line tools: one flat-or-nested object per call,
// {"key": value, ...} with ", " between members; non-finite numbers are written as null.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace delay_stability {

std::string jsonNumber(double v, int digits = 17);  // null when not finite
std::string jsonString(const std::string& s);       // quoted, escaped

class JsonObject {
 public:
  explicit JsonObject(int digits = 17) : digits_(digits) {}

  JsonObject& num(const std::string& key, double v);
  JsonObject& num(const std::string& key, const std::optional<double>& v);  // null when empty
  JsonObject& integer(const std::string& key, long v);
  JsonObject& boolean(const std::string& key, bool v);
  JsonObject& str(const std::string& key, const std::string& v);
  JsonObject& null(const std::string& key);
  // A value that is already JSON (a nested object or an array).
  JsonObject& raw(const std::string& key, const std::string& json);
  // [{"re": .., "im": ..}, ...]
  JsonObject& roots(const std::string& key, const std::vector<std::complex<double>>& roots);

  std::string text() const { return "{" + body_ + "}"; }
  int digits() const { return digits_; }

 private:
  JsonObject& member(const std::string& key, const std::string& json);
  int digits_;
  std::string body_;
};

// [a, b, ...] of JSON texts.
std::string jsonArray(const std::vector<std::string>& items);

}  // namespace delay_stability
