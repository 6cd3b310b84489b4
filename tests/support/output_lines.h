#pragma once

// Reading the JSON lines that executables print (sgad-sim, sgad-rollout, sgad_test_flood)
// out of a process's combined output. Header-only, test code only.

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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

/// The integer value of `"name":<int>` in `json`; throws std::runtime_error if absent.
inline int IntField(const std::string& json, const std::string& name) {
  const std::string key = "\"" + name + "\":";
  const size_t at = json.find(key);
  size_t used = 0;
  int value = 0;
  try {
    if (at != std::string::npos) value = std::stoi(json.substr(at + key.size()), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0) throw std::runtime_error("no integer field '" + name + "' in: " + json);
  return value;
}

/// `json` without the field `"name":<value>` (a number or a string) and its comma.
inline std::string WithoutField(const std::string& json, const std::string& name) {
  const size_t at = json.find(",\"" + name + "\":");
  if (at == std::string::npos) return json;
  size_t end = at + name.size() + 4;
  if (end < json.size() && json[end] == '"') end = json.find('"', end + 1) + 1;
  while (end < json.size() && json[end] != ',' && json[end] != '}') ++end;
  return json.substr(0, at) + json.substr(end);
}

}  // namespace testing
}  // namespace sgad
