#include "simulator/task_catalog.h"

#include <algorithm>

#include <fmt/format.h>

#include "common/check/check.h"

namespace sgad {

const std::vector<TaskInfo>& TaskCatalog() {
  static const std::vector<TaskInfo> catalog = [] {
    std::vector<TaskInfo> c = {
        {"block_push", {}, {"position"}},
        {"kitchen", {"kettle_goal"}, {"delta", "position"}},
        {"lift", {}, {"delta", "position"}},
        {"push_t", {"goal", "block"}, {"position"}},
        {"square", {"peg"}, {"delta", "position"}},
    };
    std::sort(c.begin(), c.end(), [](const TaskInfo& a, const TaskInfo& b) { return a.name < b.name; });
    return c;
  }();
  return catalog;
}

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const TaskInfo& t : TaskCatalog()) names.push_back(t.name);
  return names;
}

const TaskInfo& FindTaskInfo(const std::string& name) {
  const std::vector<TaskInfo>& catalog = TaskCatalog();
  const auto it = std::find_if(catalog.begin(), catalog.end(),
                               [&](const TaskInfo& t) { return t.name == name; });
  SGAD_THROW_UNLESS(it != catalog.end(), fmt::format("unknown task '{}'; valid tasks: {}", name,
                                                     fmt::join(TaskNames(), ", ")));
  return *it;
}

std::string ResolveDriftTarget(const TaskInfo& info, const std::string& target) {
  const std::vector<std::string>& valid = info.drift_targets;
  SGAD_THROW_UNLESS(!valid.empty(), fmt::format("task '{}' has no drift targets", info.name));
  const std::string resolved = target.empty() ? valid.front() : target;
  SGAD_THROW_UNLESS(std::find(valid.begin(), valid.end(), resolved) != valid.end(),
                    fmt::format("'{}' is not a drift target of {}; valid: {}", resolved, info.name,
                                fmt::join(valid, ", ")));
  return resolved;
}

std::string ResolveControl(const TaskInfo& info, const std::string& control) {
  const std::vector<std::string>& valid = info.controls;
  SGAD_DEMAND(!valid.empty());
  const std::string resolved = control.empty() ? valid.front() : control;
  SGAD_THROW_UNLESS(std::find(valid.begin(), valid.end(), resolved) != valid.end(),
                    fmt::format("task '{}': control '{}' is not accepted; valid controls: {}", info.name,
                                resolved, fmt::join(valid, ", ")));
  return resolved;
}

}  // namespace sgad
