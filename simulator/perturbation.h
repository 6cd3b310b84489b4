#pragma once

// Perturbations of paper §IV-C: constant-velocity drift of a named target, and
// inference-time action noise (Gaussian, or temporally correlated as in BID).

#include <random>
#include <string>

#include <Eigen/Core>

#include "simulator/task_config.h"

namespace sgad {

/// Adds configured noise to actions. Holds the correlated process' state, so use one
/// instance per episode stream and call Reset() at episode start. Not thread-safe.
class ActionNoise {
 public:
  /// `low`/`high` are the task's action bounds (same size); the config is validated.
  ActionNoise(const ActionNoiseConfig& config, Eigen::VectorXd low, Eigen::VectorXd high);

  /// Forgets the correlated process' state (the next draw starts from stationarity).
  void Reset();

  /// Returns `action` plus one draw of noise from `rng` (unchanged for type "none").
  /// The result is not clipped; Task::Step clips to the action bounds.
  Eigen::VectorXd Apply(const Eigen::VectorXd& action, std::mt19937_64& rng);

 private:
  ActionNoiseConfig config_;
  Eigen::VectorXd half_range_;
  Eigen::VectorXd state_;  // unit-variance AR(1) state; empty until the first draw
};

}  // namespace sgad
