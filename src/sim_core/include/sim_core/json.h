// The JSON layer of the suite's tools (trailer_stability, vsc_stability, trailer_batch): Debian's
// nlohmann-json (header-only). Objects keep their members in the order they were set, numbers
// are written with round-trip precision (the shortest text that reads back to the same double),
// and a number that is not finite is written as null.
#pragma once

#include <cmath>
#include <complex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sim_core {
namespace json {

// Members in insertion order, as the tools document them.
using Json = nlohmann::ordered_json;

// A number, null when it is not finite (or absent).
inline Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
inline Json number(const std::optional<double>& v) { return v ? number(*v) : Json(nullptr); }

// [{"re": .., "im": ..}, ...]
inline Json roots(const std::vector<std::complex<double>>& z) {
  Json a = Json::array();
  for (const auto& r : z) a.push_back(Json{{"re", number(r.real())}, {"im", number(r.imag())}});
  return a;
}

// JSON text: one line (indent < 0, no newline) or indented by `indent` spaces. Bytes that are
// not UTF-8 (a file name) are written as U+FFFD instead of failing.
inline std::string text(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

// Parses JSON text; std::runtime_error naming `what` when it is not JSON.
inline Json parse(const std::string& text, const std::string& what = "JSON text") {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(what + " is not valid JSON: " + e.what());
  }
}

}  // namespace json
}  // namespace sim_core
