#pragma once

// Test support: the demo-generation settings the demos tests share.

#include <cstdint>
#include <string>

#include "simulator/demos.h"

namespace sgad {

/// Settings for `episodes` demos of `task` from base seed `seed`, written to
/// <build dir>/demos_test_<task>.h5 (DemosConfig::out); the rest are the defaults.
inline DemosConfig TestDemosConfig(const std::string& task, int episodes, int64_t seed) {
  DemosConfig config;
  config.task = task;
  config.episodes = episodes;
  config.seed = seed;
  config.out = std::string(SGAD_BINARY_DIR) + "/demos_test_" + task + ".h5";
  return config;
}

}  // namespace sgad
