#include "simulator/tasks/lift/lift_expert.h"

#include <map>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

TEST_CASE_METHOD(MujocoWarningFixture, "Lift expert lifts the cube with both grasps", "[lift][expert]") {
  Lift task;
  for (const char* variance : {"low", "high"}) {
    INFO("variance " << variance);
    ExpertConfig config;
    config.variance = variance;
    LiftExpert expert(task, config);
    std::map<std::string, int> modes;
    int successes = 0;
    for (int i = 0; i < 12; ++i) {
      successes += RunExpertEpisode(task, expert, 300 + i, 400 + i) ? 1 : 0;
      ++modes[expert.Mode()];
    }
    CHECK(successes >= 11);
    CHECK(modes["faces_a"] >= 2);
    CHECK(modes["faces_b"] >= 2);
  }
}

}  // namespace
}  // namespace sgad
