#include "delay_stability/json_writer.h"

#include <cmath>
#include <cstdio>

namespace delay_stability {

std::string jsonNumber(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (c == '\n') {
      o += "\\n";
    } else if (c == '\t') {
      o += "\\t";
    } else if (u < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", u);
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

JsonObject& JsonObject::member(const std::string& key, const std::string& json) {
  if (!body_.empty()) body_ += ", ";
  body_ += jsonString(key) + ": " + json;
  return *this;
}

JsonObject& JsonObject::num(const std::string& key, double v) {
  return member(key, jsonNumber(v, digits_));
}
JsonObject& JsonObject::num(const std::string& key, const std::optional<double>& v) {
  return member(key, v ? jsonNumber(*v, digits_) : "null");
}
JsonObject& JsonObject::integer(const std::string& key, long v) {
  return member(key, std::to_string(v));
}
JsonObject& JsonObject::boolean(const std::string& key, bool v) {
  return member(key, v ? "true" : "false");
}
JsonObject& JsonObject::str(const std::string& key, const std::string& v) {
  return member(key, jsonString(v));
}
JsonObject& JsonObject::null(const std::string& key) { return member(key, "null"); }
JsonObject& JsonObject::raw(const std::string& key, const std::string& json) {
  return member(key, json);
}
JsonObject& JsonObject::roots(const std::string& key,
                              const std::vector<std::complex<double>>& roots) {
  std::vector<std::string> items;
  for (const auto& z : roots)
    items.push_back(JsonObject(digits_).num("re", z.real()).num("im", z.imag()).text());
  return member(key, jsonArray(items));
}

std::string jsonArray(const std::vector<std::string>& items) {
  std::string o = "[";
  for (std::size_t i = 0; i < items.size(); ++i) o += (i ? ", " : "") + items[i];
  return o + "]";
}

}  // namespace delay_stability
