#pragma once

// JSON lines through nlohmann-json, one style everywhere: objects keep their fields in
// the order they are added, strings are escaped, doubles print in their shortest
// round-trip exact form, and a line is compact ({"a":1,"b":"x"}). Thread-safe (no state).

#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/check/check.h"

namespace sgad {

/// A JSON value whose objects keep their insertion order.
using Json = nlohmann::ordered_json;

/// `j` as one compact line without a newline; invalid UTF-8 in strings becomes U+FFFD
/// instead of an exception.
inline std::string JsonLine(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// A number that prints like the shortest exact format: integral values without a
/// fraction ("0", "40"), others exact ("1.5"). Non-finite values become null.
inline Json JsonNumber(double v) {
  if (std::isfinite(v) && v == std::trunc(v) && std::abs(v) < 9007199254740992.0) {
    return Json(static_cast<int64_t>(v));
  }
  return Json(v);
}

/// `v` rounded to `decimals` places (0..9), for measurements whose last digits are noise
/// (timings, rates); prints as its shortest form, e.g. 800.3. Non-finite values pass.
inline double RoundTo(double v, int decimals) {
  if (!std::isfinite(v)) return v;
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

/// Parses one JSON line; throws std::invalid_argument naming `what` and the line when it
/// is not valid JSON.
inline Json ParseJsonLine(const std::string& line, const std::string& what) {
  Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  SGAD_THROW_UNLESS(!j.is_discarded(), what + ": not a JSON line: " + line);
  return j;
}

}  // namespace sgad
