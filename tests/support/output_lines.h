#pragma once

// Reading the JSON lines that executables print (sgad-sim, sgad-rollout, sgad_test_flood)
// out of a process's combined output. Header-only, test code only.

#include <regex>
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
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + name + "\":(-?[0-9]+)"))) {
    throw std::runtime_error("no integer field '" + name + "' in: " + json);
  }
  return std::stoi(m[1]);
}

}  // namespace testing
}  // namespace sgad
