#pragma once

// Test support: a Catch2 fixture that turns any MuJoCo warning into a test failure, and
// the checks every task's tests share (its rates and sizes, determinism and restores).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "simulator/expert.h"
#include "simulator/mujoco_model.h"
#include "simulator/task.h"

namespace sgad {

/// While alive, routes MuJoCo's warning and error hooks into this fixture: every warning
/// message is recorded and fails the test at teardown (unless ExpectWarnings() consumed
/// it); a MuJoCo error is fatal anyway (MuJoCo must not continue), so it is printed and
/// the test process aborts. CheckData() also fails on warning counters in an mjData.
/// Not thread-safe (the hooks are process-global); tests run serially.
class MujocoWarningFixture {
 public:
  MujocoWarningFixture() {
    Messages().clear();
    previous_warning_ = mju_user_warning;
    previous_error_ = mju_user_error;
    mju_user_warning = [](const char* msg) { Messages().emplace_back(msg); };
    mju_user_error = [](const char* msg) {
      std::fprintf(stderr, "MuJoCo error during test: %s\n", msg);
      std::abort();
    };
  }
  ~MujocoWarningFixture() {
    mju_user_warning = previous_warning_;
    mju_user_error = previous_error_;
    for (const std::string& m : Messages()) FAIL_CHECK("MuJoCo warning: " << m);
  }
  MujocoWarningFixture(const MujocoWarningFixture&) = delete;
  MujocoWarningFixture& operator=(const MujocoWarningFixture&) = delete;

  /// Fails the test if `data` has recorded any warning.
  static void CheckData(const mjData& data) {
    INFO("mjData warning counters");
    CHECK(WarningCount(data) == 0);
  }
  /// Returns and clears the warnings recorded so far (for tests that provoke one).
  static std::vector<std::string> ExpectWarnings() {
    std::vector<std::string> out;
    out.swap(Messages());
    return out;
  }

 private:
  static std::vector<std::string>& Messages() {
    static std::vector<std::string> messages;
    return messages;
  }
  void (*previous_warning_)(const char*) = nullptr;
  void (*previous_error_)(const char*) = nullptr;
};

/// Runs one episode of `expert` on `task`: resets the task from `task_seed` and the
/// expert from `expert_seed`, steps to the end; returns whether any step succeeded.
inline bool RunExpertEpisode(Task& task, Expert& expert, uint64_t task_seed, uint64_t expert_seed) {
  task.Reset(task_seed);
  expert.Reset(expert_seed);
  bool success = false;
  while (!task.Done()) success = task.Step(expert.Act()).success || success;
  return success;
}

/// What a task's interface test expects of its rates and sizes. Plain data.
struct TaskShape {
  std::string name;                         ///< Task::Name()
  double control_hz = 0.0;                  ///< Task::ControlHz() (exact)
  double physics_hz = 0.0;                  ///< Task::PhysicsHz() (approximate)
  int substeps = 0;                         ///< Task::Substeps()
  int horizon = 0;                          ///< Task::Horizon() under the default config
  int action_size = 0;                      ///< Task::ActionSize()
  int observation_size = 0;                 ///< Task::ObservationSize()
  std::vector<std::string> drift_targets;   ///< Task::DriftTargets(), in order
};

/// Checks each field of `shape` against `task` (one CHECK each).
inline void CheckTaskShape(const Task& task, const TaskShape& shape) {
  CHECK(task.Name() == shape.name);
  CHECK(task.ControlHz() == shape.control_hz);
  CHECK(task.PhysicsHz() == Approx(shape.physics_hz));
  CHECK(task.Substeps() == shape.substeps);
  CHECK(task.Horizon() == shape.horizon);
  CHECK(task.ActionSize() == shape.action_size);
  CHECK(task.ObservationSize() == shape.observation_size);
  CHECK(task.DriftTargets() == shape.drift_targets);
}

/// Checks that two tasks reset from one seed stay bit-equal under `action` for 5 steps,
/// then that a third task given the first's State() (after its own reset from another
/// seed) passes `check_restored(first, third)` and continues within 1e-12 of the first.
template <typename T, typename CheckRestored>
void CheckDeterministicAndRestores(const TaskConfig& config, const Eigen::VectorXd& action,
                                   CheckRestored check_restored) {
  T a(config), b(config);
  a.Reset(5);
  b.Reset(5);
  CHECK(a.State() == b.State());
  for (int i = 0; i < 5; ++i) {
    a.Step(action);
    b.Step(action);
  }
  CHECK(a.State() == b.State());
  T c(config);
  c.Reset(9);
  c.SetState(a.State());
  check_restored(a, c);
  a.Step(action);
  c.Step(action);
  CHECK(a.Observation().isApprox(c.Observation(), 1e-12));
}

}  // namespace sgad
