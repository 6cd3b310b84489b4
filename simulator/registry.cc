#include "simulator/registry.h"

#include <functional>
#include <map>
#include <stdexcept>
#include <utility>

#include "common/check/check.h"
#include "simulator/tasks/block_push/block_push.h"
#include "simulator/tasks/block_push/block_push_expert.h"
#include "simulator/tasks/kitchen/kitchen.h"
#include "simulator/tasks/kitchen/kitchen_expert.h"
#include "simulator/tasks/lift/lift.h"
#include "simulator/tasks/lift/lift_expert.h"
#include "simulator/tasks/push_t/push_t.h"
#include "simulator/tasks/push_t/push_t_expert.h"
#include "simulator/tasks/square/square.h"
#include "simulator/tasks/square/square_expert.h"

namespace sgad {
namespace {

/// How to build one task of the catalog, and how to build its expert.
struct TaskEntry {
  std::function<std::unique_ptr<Task>(const TaskConfig&)> make_task;
  std::function<std::unique_ptr<Expert>(Task&, const ExpertConfig&)> make_expert;
};

template <typename TaskT, typename ExpertT>
TaskEntry Entry() {
  return TaskEntry{
      [](const TaskConfig& c) -> std::unique_ptr<Task> { return std::make_unique<TaskT>(c); },
      [](Task& t, const ExpertConfig& c) -> std::unique_ptr<Expert> {
        auto* typed = dynamic_cast<TaskT*>(&t);
        SGAD_THROW_UNLESS(typed != nullptr, "expert for '" + t.Name() + "' got a task of another type");
        return std::make_unique<ExpertT>(*typed, c);
      }};
}

/// The factories, keyed by catalog name; they cover the catalog exactly.
const std::map<std::string, TaskEntry>& Entries() {
  static const std::map<std::string, TaskEntry> entries = [] {
    std::map<std::string, TaskEntry> e = {{"block_push", Entry<BlockPush, BlockPushExpert>()},
                                          {"lift", Entry<Lift, LiftExpert>()},
                                          {"push_t", Entry<PushT, PushTExpert>()},
                                          {"square", Entry<Square, SquareExpert>()},
                                          {"kitchen", Entry<Kitchen, KitchenExpert>()}};
    SGAD_DEMAND(e.size() == TaskCatalog().size());
    for (const TaskInfo& t : TaskCatalog()) SGAD_DEMAND(e.count(t.name) == 1);
    return e;
  }();
  return entries;
}

const TaskEntry& Find(const std::string& name) {
  FindTaskInfo(name);  // throws listing the valid names
  return Entries().at(name);
}

}  // namespace

std::unique_ptr<Task> MakeTask(const std::string& name, const TaskConfig& config) {
  return Find(name).make_task(config);
}

std::unique_ptr<Expert> MakeExpert(Task& task, const ExpertConfig& config) {
  return Find(task.Name()).make_expert(task, config);
}

}  // namespace sgad
