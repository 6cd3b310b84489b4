#pragma once

// The robomimic `env_args` of a recorded run, from what the simulator published about
// itself (its effective config, YAML on the config channel) rather than from a task's
// defaults. Only YAML and JSON here: the logger knows no simulator code.

#include <string>
#include <vector>

namespace sgad {

/// robomimic `env_args` JSON for task `task` as simulator config `sim_yaml` ran it:
/// {"env_name": task, "type": 2, "env_kwargs": {"horizon", "control", "drift": {"target",
/// "velocity_x", "velocity_y"}, "action_noise": {"type", "sigma", "correlation"}}}, with
/// the keys the YAML has under task_config and action_noise (a horizon of 0 and an empty
/// control mean the task's default and are then left out; sgad-sim publishes both
/// resolved). Throws std::invalid_argument naming what is
/// wrong if `sim_yaml` is not YAML or its values have the wrong types. Thread-safe.
std::string EnvArgsFromSimConfig(const std::string& task, const std::string& sim_yaml);

/// env_args for a run whose simulator config was not heard: env_name and type, and the
/// drift velocity (x, y) the observations carried when it is non-zero (`drift_velocity`
/// empty or zero: no drift key). Thread-safe.
std::string EnvArgsFromObservations(const std::string& task, const std::vector<double>& drift_velocity);

}  // namespace sgad
