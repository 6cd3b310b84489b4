#include "simulator/tasks/push_t/push_t_expert.h"

#include <map>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

/// Runs `episodes` expert episodes; returns the successes and counts modes.
int RunEpisodes(const TaskConfig& config, int episodes, std::map<std::string, int>* modes) {
  PushT task(config);
  PushTExpert expert(task, ExpertConfig{});
  int successes = 0;
  for (int i = 0; i < episodes; ++i) {
    successes += RunExpertEpisode(task, expert, 1000 + i, 2000 + i) ? 1 : 0;
    ++(*modes)[expert.Mode()];
  }
  return successes;
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT expert solves seeded episodes in both modes",
                 "[push_t][expert]") {
  std::map<std::string, int> modes;
  const int successes = RunEpisodes(TaskConfig{}, 12, &modes);
  CHECK(successes >= 10);
  CHECK(modes["left"] >= 2);
  CHECK(modes["right"] >= 2);
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT expert copes with goal and block drift",
                 "[push_t][expert][drift]") {
  for (const char* target : {"goal", "block"}) {
    INFO("drift target " << target);
    TaskConfig config;
    config.drift = DriftConfig{target, 1.0, 1.0};
    std::map<std::string, int> modes;
    CHECK(RunEpisodes(config, 6, &modes) >= 4);
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT expert is deterministic per seed", "[push_t][expert]") {
  PushT a, b;
  PushTExpert ea(a, ExpertConfig{}), eb(b, ExpertConfig{});
  a.Reset(3);
  b.Reset(3);
  ea.Reset(8);
  eb.Reset(8);
  for (int t = 0; t < 80 && !a.Done(); ++t) {
    const Eigen::VectorXd x = ea.Act(), y = eb.Act();
    REQUIRE(x == y);
    a.Step(x);
    b.Step(y);
  }
  CHECK(ea.Mode() == eb.Mode());
}

}  // namespace
}  // namespace sgad
