#pragma once

// The settings of a simulated task and of the perturbations applied to it, as config
// structs with no dependency on MuJoCo or Eigen: programs that only write simulator
// configs (a rollout runner) include this alone.

#include <string>

#include "common/config/config.h"

namespace sgad {

/// Constant-velocity drift of one named object of a task, applied once per control step.
/// Units are the task's length units per control step (mm for PushT, m for the
/// robomimic-like tasks). Plain data; not thread-safe to mutate while read.
struct DriftConfig {
  std::string target = "none";  ///< drift target name ("none" disables); see Task::DriftTargets()
  double velocity_x = 0.0;      ///< x displacement per control step
  double velocity_y = 0.0;      ///< y displacement per control step

  /// True when a target is named and its velocity is not zero.
  bool Active() const { return target != "none" && (velocity_x != 0.0 || velocity_y != 0.0); }

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("target", target);
    a.Field("velocity_x", velocity_x, InRange(-50.0, 50.0));
    a.Field("velocity_y", velocity_y, InRange(-50.0, 50.0));
  }
};

/// Inference-time action noise. "gaussian": i.i.d. N(0, sigma^2) per action dimension
/// and step. "correlated": BID-style temporally correlated noise, a stationary AR(1)
/// process n_t = rho n_{t-1} + sqrt(1 - rho^2) sigma e_t, so every step still has
/// standard deviation sigma but consecutive steps share a fraction rho of it.
/// sigma is a fraction of each dimension's half action range, so its meaning follows the
/// task's control: a position action's range is the workspace (BlockPush: 0.3 m in x),
/// a delta action's one step's reach (the gripper's: 0.05 m).
struct ActionNoiseConfig {
  std::string type = "none";  ///< "none", "gaussian" or "correlated"
  double sigma = 0.0;         ///< standard deviation, fraction of the half action range
  double correlation = 0.9;   ///< rho of the correlated variant, in [0, 1)

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("type", type, OneOf({"none", "gaussian", "correlated"}));
    a.Field("sigma", sigma, InRange(0.0, 10.0));
    a.Field("correlation", correlation, InRange(0.0, 0.999));
  }
};

/// Settings common to every task. Plain data; thread-safe to read.
struct TaskConfig {
  DriftConfig drift;  ///< constant-velocity drift of a named target
  int horizon = 0;    ///< control steps per episode; 0 uses the task's default
  /// What an action commands: "delta" (a displacement of the robot per step) or
  /// "position" (where the robot goes); "" takes the task's default, the first of
  /// Task::ControlModes(). A model serves only the control it was trained on.
  std::string control;

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("drift", drift);
    a.Field("horizon", horizon, InRange(0, 1000000));
    a.Field("control", control);  // checked against the task's ControlModes()
  }
};

}  // namespace sgad
