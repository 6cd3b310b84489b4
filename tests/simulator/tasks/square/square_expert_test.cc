#include "simulator/tasks/square/square_expert.h"

#include <map>
#include <vector>

#include <catch2/catch.hpp>

#include "simulator/demos.h"
#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

/// Runs one expert episode (the expert seeded with `seed` + 1000); returns whether it
/// succeeded.
bool RunEpisode(Square& task, SquareExpert& expert, uint64_t seed) {
  return RunExpertEpisode(task, expert, seed, seed + 1000);
}

TEST_CASE("Square variance levels follow paper Table 1", "[square][expert]") {
  const SquareVariance low = SquareVarianceLevel("low");
  CHECK(low.offset_scale == 0.08);
  CHECK(low.grasp_position == 0.008);
  CHECK(low.pick_rotation == 0.008);
  CHECK(low.peg_lateral == 0.008);
  CHECK(low.peg_height == 0.04);
  CHECK(low.nut_height == 0.04);
  CHECK(SquareVarianceLevel("medium").offset_scale == 0.25);
  CHECK(SquareVarianceLevel("medium").peg_height == 0.05);
  const SquareVariance high = SquareVarianceLevel("high");
  CHECK(high.offset_scale == 0.3);
  CHECK(high.grasp_position == 0.009);
  CHECK(high.nut_height == 0.055);
  CHECK_THROWS_WITH(SquareVarianceLevel("extreme"),
                    Catch::Contains("'extreme'") && Catch::Contains("low, medium, high"));
  Square task;
  ExpertConfig config;
  config.variance = "Low";
  CHECK_THROWS_WITH(SquareExpert(task, config), Catch::Contains("valid levels: low, medium, high"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square expert puts the nut on the peg with both grasps",
                 "[square][expert]") {
  Square task;
  SquareExpert expert(task, ExpertConfig{});
  std::map<std::string, int> modes;
  int successes = 0;
  for (uint64_t i = 0; i < 6; ++i) {
    successes += RunEpisode(task, expert, 300 + i) ? 1 : 0;
    ++modes[expert.Mode()];
    CHECK(task.NutOnPeg());
    CHECK(task.NutReleased());
  }
  CHECK(successes == 6);
  CHECK(modes["left_bar"] >= 2);
  CHECK(modes["right_bar"] >= 2);
  for (const char* variance : {"medium", "high"}) {
    INFO("variance " << variance);
    ExpertConfig config;
    config.variance = variance;
    SquareExpert varied(task, config);
    CHECK(RunEpisode(task, varied, 40));
  }
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square expert under position control commands the same motion",
                 "[square][expert]") {
  TaskConfig config;
  config.control = "position";
  Square position(config);
  Square delta;
  SquareExpert by_position(position, ExpertConfig{});
  SquareExpert by_delta(delta, ExpertConfig{});
  position.Reset(301);
  delta.Reset(301);
  by_position.Reset(301);
  by_delta.Reset(301);
  int steps = 0;
  while (!delta.Done()) {
    const Eigen::VectorXd a = by_position.Act();
    REQUIRE(a.size() == 10);
    position.Step(a);
    delta.Step(by_delta.Act());
    ++steps;
    // Rounding apart, the two runs are one.
    REQUIRE((position.GripPosition() - delta.GripPosition()).norm() < 1e-6);
  }
  CHECK(delta.Success());
  CHECK(position.Success());
  CHECK(position.StepCount() == steps);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square expert episodes repeat exactly per seed", "[square][expert]") {
  Square task;
  SquareExpert expert(task, ExpertConfig{});
  std::vector<Eigen::VectorXd> first, second;
  for (std::vector<Eigen::VectorXd>* run : {&first, &second}) {
    task.Reset(7);
    expert.Reset(8);
    while (!task.Done()) {
      run->push_back(expert.Act());
      task.Step(run->back());
    }
    run->push_back(task.State());
  }
  CHECK(first == second);
  // Another expert seed takes another path.
  task.Reset(7);
  expert.Reset(9);
  bool differs = false;
  for (size_t t = 0; t + 1 < first.size() && !task.Done(); ++t) {
    const Eigen::VectorXd a = expert.Act();
    differs = differs || !a.isApprox(first[t]);
    task.Step(a);
  }
  CHECK(differs);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square expert follows a drifting peg", "[square][expert][drift]") {
  TaskConfig config;
  config.drift = DriftConfig{"peg", 0.002, 0.002};
  Square task(config);
  SquareExpert expert(task, ExpertConfig{});
  int successes = 0;
  for (uint64_t i = 0; i < 3; ++i) successes += RunEpisode(task, expert, 500 + i) ? 1 : 0;
  CHECK(successes == 3);
  CheckData(task.data());
}

TEST_CASE("sgad-demos reports both Square grasp modes", "[square][expert][demos]") {
  DemosConfig config;
  config.task = "square";
  config.episodes = 8;
  config.seed = 1;
  const DemosSummary summary = GenerateDemos(config);
  CHECK(summary.succeeded == 8);
  REQUIRE(summary.modes.size() == 2);
  CHECK(summary.modes.at("left_bar") >= 2);
  CHECK(summary.modes.at("right_bar") >= 2);
  CHECK_THAT(summary.Json(), Catch::Contains("\"left_bar\"") && Catch::Contains("\"right_bar\""));
}

}  // namespace
}  // namespace sgad
