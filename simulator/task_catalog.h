#pragma once

// The one list of simulated tasks, with what programs that do not simulate need to know
// of each (its drift targets and controls). No MuJoCo here: a rollout runner checks task names and
// drift targets against it, and the registry (simulator/registry.h) builds exactly these
// tasks.

#include <string>
#include <vector>

namespace sgad {

/// A task as the catalog lists it. Plain data.
struct TaskInfo {
  std::string name;  ///< registry name, e.g. "push_t"
  /// Names accepted as DriftConfig::target (besides "none"); the first is the default.
  std::vector<std::string> drift_targets;
  /// Values accepted as TaskConfig::control ("delta", "position"); the first is the default.
  std::vector<std::string> controls;
};

/// Every task, sorted by name. Thread-safe.
const std::vector<TaskInfo>& TaskCatalog();

/// Names of all tasks, sorted. Thread-safe.
std::vector<std::string> TaskNames();

/// The catalog entry of task `name`. Throws std::invalid_argument "unknown task '<name>';
/// valid tasks: ..." for a name it does not list. Thread-safe.
const TaskInfo& FindTaskInfo(const std::string& name);

/// The drift target a config names for task `info`: `target` itself if the task has it,
/// the task's default target if `target` is empty. Throws std::invalid_argument listing
/// the valid targets otherwise (also when the task has none). Thread-safe.
std::string ResolveDriftTarget(const TaskInfo& info, const std::string& target);

/// The control a config names for task `info`: `control` itself if the task takes it, the
/// task's default if `control` is empty. Throws std::invalid_argument "task '<name>':
/// control '<c>' is not accepted; valid controls: ..." otherwise. Thread-safe.
std::string ResolveControl(const TaskInfo& info, const std::string& control);

}  // namespace sgad
