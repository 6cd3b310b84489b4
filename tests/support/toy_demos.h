#pragma once

// A small robomimic-format demonstration file for the training tests.

#include <cmath>
#include <string>

#include "common/robomimic/robomimic.h"

namespace sgad::testing {

/// Writes `n` demos of `length` steps to `path`: a point circling the PushT workspace
/// centre at a per-demo phase; obs/pos (2), obs/phase (1), obs/keypoint (18, the
/// position repeated) and obs/agent_pos (2); the action is the next position. Returns path.
inline std::string WriteCircleDemos(const std::string& path, int n, int length) {
  RobomimicWriter writer(path, R"({"env_name": "toy", "type": 0, "env_kwargs": {}})");
  for (int e = 0; e < n; ++e) {
    RobomimicEpisode ep;
    RowMatrix pos(length, 2), phase(length, 1), keypoint(length, 18), act(length, 2);
    const double phi = 2 * M_PI * e / n;
    for (int t = 0; t < length; ++t) {
      const double a = phi + 0.15 * t;
      pos(t, 0) = 256 + 100 * std::cos(a);
      pos(t, 1) = 256 + 100 * std::sin(a);
      phase(t, 0) = std::cos(phi);
      for (int k = 0; k < 9; ++k) keypoint.block(t, 2 * k, 1, 2) = pos.row(t);
      act(t, 0) = 256 + 100 * std::cos(a + 0.15);
      act(t, 1) = 256 + 100 * std::sin(a + 0.15);
    }
    ep.obs = {{"pos", pos}, {"phase", phase}, {"keypoint", keypoint}, {"agent_pos", pos}};
    ep.next_obs = ep.obs;
    ep.actions = act;
    ep.rewards = Eigen::VectorXd::Zero(length);
    ep.dones.assign(static_cast<size_t>(length), 0);
    ep.dones.back() = 1;
    writer.Append(ep);
  }
  writer.Close();
  return path;
}

}  // namespace sgad::testing
