#pragma once

// Reading the JSON lines that executables print (sgad-sim, sgad-rollout, sgad_test_flood)
// out of a process's combined output, with nlohmann-json. Header-only, test code only.

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/json/json.h"

namespace sgad {
namespace testing {

/// The lines of `output` that start with `prefix`, in order.
inline std::vector<std::string> LinesStartingWith(const std::string& output, const std::string& prefix) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) lines.push_back(line);
  }
  return lines;
}

/// The integer value of field `name` of the JSON line `json`; throws std::runtime_error
/// if the line does not parse or has no such integer field.
inline int IntField(const std::string& json, const std::string& name) {
  const Json j = Json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains(name) || !j.at(name).is_number_integer()) {
    throw std::runtime_error("no integer field '" + name + "' in: " + json);
  }
  return j.at(name).get<int>();
}

/// The JSON line `json` without field `name` (unchanged if it has none or does not parse).
inline std::string WithoutField(const std::string& json, const std::string& name) {
  Json j = Json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains(name)) return json;
  j.erase(name);
  return JsonLine(j);
}

}  // namespace testing
}  // namespace sgad
