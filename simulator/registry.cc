#include "simulator/registry.h"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <utility>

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

/// One registered task: how to build it, and how to build its expert.
struct TaskEntry {
  std::string name;
  std::function<std::unique_ptr<Task>(const TaskConfig&)> make_task;
  std::function<std::unique_ptr<Expert>(Task&, const ExpertConfig&)> make_expert;
};

template <typename TaskT, typename ExpertT>
TaskEntry Entry(std::string name) {
  return TaskEntry{
      std::move(name),
      [](const TaskConfig& c) -> std::unique_ptr<Task> { return std::make_unique<TaskT>(c); },
      [](Task& t, const ExpertConfig& c) -> std::unique_ptr<Expert> {
        auto* typed = dynamic_cast<TaskT*>(&t);
        if (typed == nullptr) {
          throw std::invalid_argument("expert for '" + t.Name() + "' got a task of another type");
        }
        return std::make_unique<ExpertT>(*typed, c);
      }};
}

const std::vector<TaskEntry>& Entries() {
  static const std::vector<TaskEntry> entries = [] {
    std::vector<TaskEntry> e = {Entry<PushT, PushTExpert>("push_t"),
                                 Entry<Lift, LiftExpert>("lift"),
                                 Entry<BlockPush, BlockPushExpert>("block_push"),
                                 Entry<Square, SquareExpert>("square"),
                                 Entry<Kitchen, KitchenExpert>("kitchen")};
    std::sort(e.begin(), e.end(),
              [](const TaskEntry& a, const TaskEntry& b) { return a.name < b.name; });
    return e;
  }();
  return entries;
}

const TaskEntry& Find(const std::string& name) {
  for (const TaskEntry& e : Entries()) {
    if (e.name == name) return e;
  }
  std::string valid;
  for (const std::string& n : TaskNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown task '" + name + "'; valid tasks: " + valid);
}

}  // namespace

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const TaskEntry& e : Entries()) names.push_back(e.name);
  return names;
}

std::unique_ptr<Task> MakeTask(const std::string& name, const TaskConfig& config) {
  return Find(name).make_task(config);
}

std::unique_ptr<Expert> MakeExpert(Task& task, const ExpertConfig& config) {
  return Find(task.Name()).make_expert(task, config);
}

}  // namespace sgad
