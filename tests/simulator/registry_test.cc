#include "simulator/registry.h"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

TEST_CASE("The registry lists its tasks and rejects unknown names", "[registry]") {
  const std::vector<std::string> names = TaskNames();
  REQUIRE_FALSE(names.empty());
  CHECK(std::is_sorted(names.begin(), names.end()));
  CHECK(std::find(names.begin(), names.end(), "push_t") != names.end());
  try {
    MakeTask("no_such_task");
    FAIL("expected std::invalid_argument");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("no_such_task"));
    for (const std::string& n : names) CHECK_THAT(e.what(), Catch::Contains(n));
  }
}

TEST_CASE("The registry builds exactly the tasks of the catalog, with its drift targets", "[registry]") {
  const std::vector<TaskInfo>& catalog = TaskCatalog();
  REQUIRE(catalog.size() == TaskNames().size());
  for (const TaskInfo& info : catalog) {
    INFO(info.name);
    const std::unique_ptr<Task> task = MakeTask(info.name);
    CHECK(task->Name() == info.name);
    CHECK(task->DriftTargets() == info.drift_targets);
    CHECK(&FindTaskInfo(info.name) == &info);
  }
  CHECK_THROWS_WITH(FindTaskInfo("pushy"),
                    "unknown task 'pushy'; valid tasks: block_push, kitchen, lift, push_t, square");
}

TEST_CASE("A drift target resolves to the task's default or is refused with the valid ones", "[registry]") {
  CHECK(ResolveDriftTarget(FindTaskInfo("push_t"), "") == "goal");
  CHECK(ResolveDriftTarget(FindTaskInfo("push_t"), "block") == "block");
  CHECK_THROWS_WITH(ResolveDriftTarget(FindTaskInfo("push_t"), "moon"),
                    "'moon' is not a drift target of push_t; valid: goal, block");
  CHECK_THROWS_WITH(ResolveDriftTarget(FindTaskInfo("lift"), ""), "task 'lift' has no drift targets");
}

TEST_CASE("Every task rejects an unknown drift target, listing the valid ones", "[registry]") {
  for (const std::string& name : TaskNames()) {
    TaskConfig config;
    config.drift.target = "moon";
    try {
      MakeTask(name, config);
      FAIL("expected std::invalid_argument for " << name);
    } catch (const std::invalid_argument& e) {
      for (const std::string& t : MakeTask(name)->DriftTargets()) CHECK_THAT(e.what(), Catch::Contains(t));
    }
  }
}

TEST_CASE("Every task accepts each of its controls and refuses others, listing its own", "[registry]") {
  for (const std::string& name : TaskNames()) {
    INFO(name);
    const std::vector<std::string> modes = MakeTask(name)->ControlModes();
    REQUIRE_FALSE(modes.empty());
    std::set<Eigen::Index> sizes;  // each control its own action shape: a task that
                                   // listed a control it ignores would fail here
    for (const std::string& mode : modes) {
      TaskConfig config;
      config.control = mode;
      const std::unique_ptr<Task> task = MakeTask(name, config);
      CHECK(sizes.insert(task->ActionSize()).second);
      CHECK(task->Control() == mode);
      CHECK(task->EnvArgsJson().find("\"control\":\"" + mode + "\"") != std::string::npos);
      CHECK(task->HoldAction().size() == task->ActionLow().size());
    }
    TaskConfig config;
    config.control = "velocity";
    try {
      MakeTask(name, config);
      FAIL("expected std::invalid_argument for " << name);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains("control 'velocity'"));
      for (const std::string& mode : modes) CHECK_THAT(e.what(), Catch::Contains(mode));
    }
  }
}

// The smoke test: every registered task, without and with each drift target, stepped with
// uniformly random in-bounds actions, keeps finite observations and no MuJoCo warnings.
TEST_CASE_METHOD(MujocoWarningFixture, "Smoke: every task steps with random actions", "[registry][smoke]") {
  for (const std::string& name : TaskNames()) {
    std::vector<TaskConfig> configs(1);
    for (const std::string& target : MakeTask(name)->DriftTargets()) {
      TaskConfig c;
      c.drift = DriftConfig{target, 1.5, -1.0};
      configs.push_back(c);
    }
    for (const std::string& mode : MakeTask(name)->ControlModes()) {
      TaskConfig c;
      c.control = mode;
      configs.push_back(c);
    }
    for (const TaskConfig& config : configs) {
      INFO("task " << name << ", drift target " << config.drift.target << ", control " << config.control);
      std::unique_ptr<Task> task = MakeTask(name, config);
      CHECK(task->Name() == name);
      CHECK(task->ControlHz() > 0.0);
      CHECK(task->Horizon() > 0);
      const Eigen::VectorXd low = task->ActionLow(), high = task->ActionHigh();
      std::mt19937_64 rng(42);
      for (uint64_t seed = 0; seed < 3; ++seed) {
        task->Reset(seed);
        REQUIRE(task->Observation().size() == task->ObservationSize());
        REQUIRE(task->ActionSize() == task->HoldAction().size());
        for (int t = 0; t < 60 && !task->Done(); ++t) {
          Eigen::VectorXd action(task->ActionSize());
          for (Eigen::Index i = 0; i < action.size(); ++i) {
            action[i] = std::uniform_real_distribution<double>(low[i], high[i])(rng);
          }
          const StepResult r = task->Step(t % 10 == 9 ? task->HoldAction() : action);
          REQUIRE(task->Observation().allFinite());
          REQUIRE(task->State().allFinite());
          REQUIRE(std::isfinite(r.reward));
        }
        CheckData(task->data());
      }
    }
  }
}

// Any action can drive a contact-rich model unstable (a policy did, on Square). Every
// task then ends the episode, failed, with the score it had, and does not throw: a
// simulator process must outlive its worst episode.
TEST_CASE("Every task ends an episode whose physics diverges, failed, without throwing", "[registry]") {
  for (const std::string& name : TaskNames()) {
    INFO("task " << name);
    std::unique_ptr<Task> task = MakeTask(name);
    task->Reset(5);
    StepResult first = task->Step(task->HoldAction());
    REQUIRE_FALSE(first.diverged);
    REQUIRE_FALSE(first.done);
    const double score = task->Score();
    CHECK(task->divergence().empty());
    // Positions and velocities beyond MuJoCo's limit make its next step warn and reset its
    // data (a quasi-static task zeroes the velocities itself; the positions still count).
    Eigen::VectorXd state = task->State();
    const int nq = task->model().nq, nv = task->model().nv;
    state.segment(1, nq + nv).setConstant(1e12);
    task->SetState(state);
    StepResult r;
    REQUIRE_NOTHROW(r = task->Step(task->HoldAction()));
    CHECK(r.diverged);
    CHECK(r.done);
    CHECK_FALSE(r.success);
    CHECK(task->Done());
    CHECK(task->StepCount() == 2);
    CHECK(task->Score() == score);
    CHECK(task->divergence().find("MuJoCo warnings") != std::string::npos);
    CHECK_THROWS_AS(task->Step(task->HoldAction()), std::logic_error);  // the episode is over
    // The next episode starts clean.
    task->Reset(6);
    CHECK(task->divergence().empty());
    CHECK_FALSE(task->Step(task->HoldAction()).diverged);
  }
}

}  // namespace
}  // namespace sgad
