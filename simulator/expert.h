#pragma once

// Scripted experts: privileged-state controllers that produce demonstrations, with
// seeded, configurable variety (multimodality).

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "common/config/config.h"

namespace sgad {

/// Settings shared by the scripted experts. Plain data.
struct ExpertConfig {
  /// Dataset variance level "low", "medium" or "high": scales the Lift expert's approach
  /// spread (x1, x2, x3) and selects the Square expert's paper Table 1 perturbations
  /// (SquareVarianceLevel). The PushT and BlockPush experts have no variance knob and
  /// ignore it (their variety comes from the seeded modes).
  std::string variance = "low";
  double mode_balance = 0.5;  ///< probability of the first behaviour mode, in [0, 1]

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("variance", variance, OneOf({"low", "medium", "high"}));
    a.Field("mode_balance", mode_balance, InRange(0.0, 1.0));
  }
};

/// A scripted controller bound to one task instance (which must outlive it). It reads
/// the task's privileged state. Not thread-safe; use one per task.
class Expert {
 public:
  virtual ~Expert() = default;
  /// Starts an episode: call right after Task::Reset(). Draws the episode's behaviour
  /// choices from a std::mt19937_64 seeded with `seed`.
  virtual void Reset(uint64_t seed) = 0;
  /// The action for the task's current state (in the task's action units).
  virtual Eigen::VectorXd Act() = 0;
  /// The behaviour mode this episode realised so far (e.g. "left"/"right"); "" if none yet.
  virtual std::string Mode() const = 0;
  /// True if ExpertConfig::variance changes this expert (Lift, Square); datasets record
  /// the level only then.
  virtual bool UsesVariance() const { return false; }
};

/// An Expert bound to one task of type `T` (which must outlive it): holds the task, the
/// validated config, the episode's random engine (each Reset() seeds it) and the mode
/// realised so far. Not thread-safe.
template <typename T>
class TaskExpert : public Expert {
 public:
  std::string Mode() const override { return mode_; }

 protected:
  /// Binds to `task`; throws std::invalid_argument naming a bad `config` field.
  TaskExpert(const T& task, const ExpertConfig& config) : task_(task), config_(config) {
    ValidateConfig(config_);
  }

  const T& task_;        ///< the task this expert drives
  ExpertConfig config_;  ///< the validated settings
  std::mt19937_64 rng_;  ///< the episode's randomness, seeded by Reset()
  std::string mode_;     ///< the behaviour mode realised so far ("" if none yet)
};

}  // namespace sgad
