#include "simulator/tasks/kitchen/kitchen_expert.h"

#include <algorithm>
#include <string>
#include <variant>
#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"
#include "simulator/demos.h"
#include "tests/simulator/demos_test_support.h"
#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

using S = KitchenSubtask;

/// Runs one expert episode; returns the number of completed sub-tasks.
int RunEpisode(Kitchen& task, KitchenExpert& expert, uint64_t seed) {
  task.Reset(seed);
  expert.Reset(seed + 1000);
  while (!task.Done()) task.Step(expert.Act());
  return task.CompletedCount();
}

ExpertConfig Variance(const char* level) {
  ExpertConfig c;
  c.variance = level;
  return c;
}

TEST_CASE("Kitchen expert variance levels", "[kitchen][expert]") {
  CHECK(KitchenVarianceDescription("low") == "microwave, kettle, light_switch, slide_cabinet");
  CHECK_THROWS_WITH(KitchenVarianceDescription("extreme"),
                    Catch::Contains("'extreme'") && Catch::Contains("low, medium, high"));
  Kitchen task;
  CHECK_THROWS_WITH(KitchenExpert(task, Variance("Low")), Catch::Contains("'Low'") && Catch::Contains("low, medium, high"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen expert completes four sub-tasks in varied orders",
                 "[kitchen][expert]") {
  Kitchen task;
  KitchenExpert expert(task, ExpertConfig{});
  std::set<std::string> orders;
  const std::set<S> low_set = {S::kMicrowave, S::kKettle, S::kLightSwitch, S::kSlideCabinet};
  for (uint64_t i = 0; i < 8; ++i) {
    INFO("seed " << i);
    CHECK(RunEpisode(task, expert, 40 + i) == 4);
    CHECK(task.Success());
    CHECK(task.StepCount() < kKitchenHorizon);
    const std::vector<S>& plan = expert.Plan();
    REQUIRE(plan.size() == 4);
    CHECK(std::set<S>(plan.begin(), plan.end()) == low_set);
    for (const S s : plan) CHECK(task.Completed(s));
    const std::string mode = expert.Mode();
    orders.insert(mode);
    CHECK(std::count(mode.begin(), mode.end(), '>') == 3);
  }
  CHECK(orders.size() >= 5);
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen expert at medium and high variance", "[kitchen][expert]") {
  Kitchen task;
  KitchenExpert medium(task, Variance("medium"));
  KitchenExpert high(task, Variance("high"));
  std::set<S> used;
  for (uint64_t i = 0; i < 4; ++i) {
    INFO("seed " << i);
    CHECK(RunEpisode(task, medium, 60 + i) == 4);
    const std::vector<S>& plan = medium.Plan();
    CHECK(std::count(plan.begin(), plan.end(), S::kMicrowave) == 1);
    CHECK(std::count(plan.begin(), plan.end(), S::kKettle) == 1);
    CHECK(RunEpisode(task, high, 70 + i) == 4);
    CHECK(std::set<S>(high.Plan().begin(), high.Plan().end()).size() == 4);
    used.insert(high.Plan().begin(), high.Plan().end());
    used.insert(plan.begin(), plan.end());
  }
  // Both burners, the hinge cabinet and the rest all get done somewhere.
  CHECK(used.size() >= 6);
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen expert follows a drifting kettle goal", "[kitchen][expert][drift]") {
  TaskConfig config;
  config.drift = DriftConfig{"kettle_goal", 0.0005, -0.0005};
  Kitchen task(config);
  KitchenExpert expert(task, ExpertConfig{});
  for (uint64_t i = 0; i < 2; ++i) {
    CHECK(RunEpisode(task, expert, 80 + i) == 4);
    CHECK(task.Completed(S::kKettle));
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen expert episodes repeat exactly per seed", "[kitchen][expert]") {
  Kitchen task;
  KitchenExpert expert(task, Variance("high"));
  std::vector<Eigen::VectorXd> runs[2];
  for (auto& run : runs) {
    task.Reset(7);
    expert.Reset(8);
    while (!task.Done()) {
      run.push_back(expert.Act());
      task.Step(run.back());
    }
  }
  CHECK(runs[0] == runs[1]);
}

TEST_CASE("Kitchen demos: robomimic layout and p1..p4", "[kitchen][demos][robomimic]") {
  DemosConfig config = TestDemosConfig("kitchen", 3, 2);
  const std::string path = config.out;
  config.valid_fraction = 0.34;
  const DemosSummary summary = GenerateDemos(config);
  CHECK(summary.succeeded == 3);
  REQUIRE(summary.stages_at_least.size() == 4);
  CHECK(summary.stages_at_least[3] == summary.succeeded);
  const std::string json = summary.Json();
  CHECK_THAT(json, Catch::Contains("\"success_rate\":1.0") && Catch::Contains("\"p1\":1.0") &&
                       Catch::Contains("\"p4\":1.0}"));
  RobomimicReader reader(path);
  CHECK_THAT(reader.EnvArgs(), Catch::Contains("\"env_name\":\"kitchen\""));
  const std::vector<std::string> demos = reader.DemoNames();
  REQUIRE(demos.size() == 3);
  int64_t total = 0;
  for (const std::string& name : demos) {
    const RobomimicEpisode e = reader.ReadEpisode(name);
    const int64_t n = e.NumSamples();
    total += n;
    CHECK(e.actions.cols() == 7);
    CHECK(e.states.rows() == n);
    CHECK(e.rewards[n - 1] == 1.0);
    CHECK(e.dones.back() == 1);
    REQUIRE(e.obs.size() == 5);
    CHECK(e.obs.at("object_qpos").cols() == 6);
    CHECK(e.obs.at("kettle_pose").cols() == 7);
    for (const auto& [key, m] : e.obs) CHECK(e.next_obs.at(key).topRows(n - 1) == m.bottomRows(n - 1));
    CHECK(summary.modes.count(std::get<std::string>(e.attributes.at("mode"))) == 1);
  }
  CHECK(reader.Total() == total);
  CHECK(reader.Mask("train").size() + reader.Mask("valid").size() == 3);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace sgad
