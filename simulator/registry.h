#pragma once

// Factories for the simulated tasks of the task catalog (simulator/task_catalog.h, the one
// list of task names) and for their experts.

#include <memory>
#include <string>
#include <vector>

#include "simulator/expert.h"
#include "simulator/task.h"
#include "simulator/task_catalog.h"

namespace sgad {

/// Builds task `name` with `config`. Throws std::invalid_argument listing the valid
/// names for an unknown one, or naming the problem for a bad config. Thread-safe.
std::unique_ptr<Task> MakeTask(const std::string& name, const TaskConfig& config = {});

/// Builds the scripted expert of `task` (which must outlive it). Throws
/// std::invalid_argument if the task has no expert. Thread-safe.
std::unique_ptr<Expert> MakeExpert(Task& task, const ExpertConfig& config = {});

}  // namespace sgad
