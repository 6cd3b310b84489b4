#include "simulator/tasks/kitchen/kitchen.h"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

using S = KitchenSubtask;

const S kJointSubtasks[] = {S::kBottomBurner, S::kTopBurner,    S::kLightSwitch,
                            S::kSlideCabinet, S::kHingeCabinet, S::kMicrowave};

double Goal(const Kitchen& task, S s) { return task.SubtaskGoal(s)[0]; }

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen interface", "[kitchen]") {
  Kitchen task;
  CheckTaskShape(task, {"kitchen", 12.5, 200.0, 16, 280, 7, 22, {"kettle_goal"}});
  CHECK(task.NumStages() == 4);
  CHECK(task.EndsOnSuccess());
  TaskConfig bad;
  bad.drift.target = "kettle";
  CHECK_THROWS_WITH(Kitchen(bad), Catch::Contains("valid targets: none, kettle_goal"));
  CHECK_THROWS_AS(task.DriftTargetPosition("kettle"), std::invalid_argument);
  CHECK_THROWS_WITH(task.JointValue(S::kKettle), Catch::Contains("kettle has no joint"));
  CHECK_THROWS_WITH(KitchenSubtaskFromName("oven"), Catch::Contains("'oven'") && Catch::Contains("microwave"));
  CHECK_THROWS_AS(KitchenSubtaskName(7), std::invalid_argument);
  for (int i = 0; i < kKitchenSubtaskCount; ++i) {
    CHECK(static_cast<int>(KitchenSubtaskFromName(KitchenSubtaskName(i))) == i);
  }
  task.Reset(3);
  const auto obs = task.ObservationByKey();
  REQUIRE(obs.size() == 5);
  CHECK(obs.at("robot0_eef_pos").isApprox(task.GripPosition()));
  CHECK(obs.at("robot0_eef_quat").norm() == Approx(1.0));
  CHECK(obs.at("robot0_gripper_qpos").isApprox(task.FingerOpenings()));
  for (int i = 0; i < kKitchenJointCount; ++i) {
    CHECK(obs.at("object_qpos")[i] == task.JointValue(static_cast<S>(i)));
  }
  CHECK(obs.at("kettle_pose").head<3>().isApprox(task.KettlePosition()));
  CHECK(obs.at("kettle_pose").tail<4>().norm() == Approx(1.0));
  CHECK(task.HoldAction() == (Eigen::VectorXd(7) << 0, 0, 0, 0, 0, 0, -1).finished());
  CHECK_THAT(task.EnvArgsJson(), Catch::Contains("\"env_name\":\"kitchen\"") &&
                                     Catch::Contains("\"bonus_thresh\":0.3"));
}

TEST_CASE("Kitchen joint ranges are the original scene's", "[kitchen]") {
  Kitchen task;
  const mjModel& m = task.model();
  const std::pair<const char*, std::pair<double, double>> ranges[] = {
      {"bottom_burner", {-1.57, 0.0}}, {"top_burner", {-1.57, 0.0}},   {"light_switch", {-0.7, 0.0}},
      {"slide_cabinet", {0.0, 0.44}},  {"hinge_cabinet", {0.0, 1.57}}, {"microwave", {-2.094, 0.0}}};
  for (const auto& [name, range] : ranges) {
    INFO(name);
    const int j = mj_name2id(&m, mjOBJ_JOINT, name);
    REQUIRE(j >= 0);
    CHECK(m.jnt_limited[j]);
    CHECK(m.jnt_range[2 * j] == Approx(range.first));
    CHECK(m.jnt_range[2 * j + 1] == Approx(range.second));
  }
  CHECK(m.jnt_type[mj_name2id(&m, mjOBJ_JOINT, "slide_cabinet")] == mjJNT_SLIDE);
  CHECK(m.jnt_type[mj_name2id(&m, mjOBJ_JOINT, "microwave")] == mjJNT_HINGE);
  CHECK(m.jnt_type[mj_name2id(&m, mjOBJ_JOINT, "kettle")] == mjJNT_FREE);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen resets every object closed, none completed", "[kitchen]") {
  Kitchen task;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    task.Reset(seed);
    for (const S s : kJointSubtasks) {
      CHECK(std::abs(task.JointValue(s)) <= 0.02 + 1e-12);
      CHECK_FALSE(task.SubtaskSatisfied(s));
    }
    CHECK_FALSE(task.SubtaskSatisfied(S::kKettle));
    CHECK((task.KettlePosition().head<2>() - Eigen::Vector2d(-0.269, 0.35)).cwiseAbs().maxCoeff() <= 0.02);
    CHECK(task.KettlePosition().z() == Approx(1.62));
    CHECK(task.KettleGoal().isApprox(Eigen::Vector3d(-0.23, 0.75, 1.62)));
    CHECK(task.CompletedCount() == 0);
    CHECK(task.Reward() == 0.0);
  }
  task.Reset(5);
  const Eigen::VectorXd first = task.State();
  task.Reset(6);
  task.Reset(5);
  CHECK(task.State() == first);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen sub-task tests on hand-placed states", "[kitchen]") {
  Kitchen task;
  task.Reset(0);
  SECTION("each articulated object at its goal completes exactly its sub-task") {
    for (const S s : kJointSubtasks) {
      INFO(KitchenSubtaskName(static_cast<int>(s)));
      task.Reset(0);
      task.SetJointValue(s, Goal(task, s));
      CHECK(task.SubtaskSatisfied(s));
      const StepResult r = task.Step(task.HoldAction());
      CHECK(task.Completed(s));
      CHECK(task.CompletedCount() == 1);
      CHECK(r.reward == 0.25);
      CHECK_FALSE(r.success);
      CHECK_FALSE(r.done);
      // Latched: closing the object again keeps the sub-task completed.
      task.SetJointValue(s, 0.0);
      task.Step(task.HoldAction());
      CHECK(task.Completed(s));
      CHECK(task.Score() == 0.25);
    }
  }
  SECTION("just inside and just outside the 0.3 threshold") {
    for (const S s : kJointSubtasks) {
      INFO(KitchenSubtaskName(static_cast<int>(s)));
      const double goal = Goal(task, s);
      const double toward_rest = goal > 0 ? -1.0 : 1.0;
      task.Reset(0);
      task.SetJointValue(s, goal + toward_rest * 0.29);
      CHECK(task.SubtaskSatisfied(s));
      task.SetJointValue(s, goal + toward_rest * 0.31);
      CHECK_FALSE(task.SubtaskSatisfied(s));
      task.Step(task.HoldAction());
      CHECK_FALSE(task.Completed(s));
      CHECK(task.CompletedCount() == 0);
    }
  }
  SECTION("a knob turned too far fails") {
    task.SetJointValue(S::kBottomBurner, -1.5);
    task.SetJointValue(S::kTopBurner, -1.57);
    task.Step(task.HoldAction());
    CHECK(task.CompletedCount() == 0);
  }
  SECTION("the kettle on the top-left burner completes; short of it does not") {
    task.PlaceKettle(Eigen::Vector3d(-0.23, 0.75, 1.62), -0.12);
    CHECK(task.SubtaskDistance(S::kKettle) < 0.01);
    task.Step(task.HoldAction());
    CHECK(task.Completed(S::kKettle));
    CHECK(task.KettlePosition().z() == Approx(1.62).margin(0.002));  // it rests there
    task.Reset(0);
    task.PlaceKettle(Eigen::Vector3d(-0.23, 0.43, 1.62), 0.0);
    CHECK(task.SubtaskDistance(S::kKettle) > 0.3);
    task.Step(task.HoldAction());
    CHECK_FALSE(task.Completed(S::kKettle));
    task.PlaceKettle(Eigen::Vector3d(-0.23, 0.75, 1.95), 0.0);  // lifted high above the goal
    CHECK_FALSE(task.SubtaskSatisfied(S::kKettle));
  }
  SECTION("four completed sub-tasks are success and end the episode") {
    task.SetJointValue(S::kMicrowave, -0.75);
    task.SetJointValue(S::kLightSwitch, -0.69);
    task.SetJointValue(S::kSlideCabinet, 0.37);
    StepResult r = task.Step(task.HoldAction());
    CHECK(task.CompletedCount() == 3);
    CHECK(r.reward == 0.75);
    CHECK_FALSE(r.done);
    task.PlaceKettle(Eigen::Vector3d(-0.23, 0.75, 1.62), 0.0);
    r = task.Step(task.HoldAction());
    CHECK(task.CompletedCount() == 4);
    CHECK(r.success);
    CHECK(r.done);
    CHECK(r.reward == 1.0);
    CHECK(task.StagesCompleted() == 4);
  }
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen objects move only when the gripper touches them", "[kitchen]") {
  Kitchen task;
  task.Reset(1);
  const Eigen::VectorXd before = task.Observation().segment(9, 13);
  // The gripper waves about in free space above the counter for 5 s.
  for (int t = 0; t < 60; ++t) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
    a[0] = t % 20 < 10 ? 0.3 : -0.3;
    a[5] = 0.2;
    task.Step(a);
  }
  CHECK((task.Observation().segment(9, 13) - before).cwiseAbs().maxCoeff() < 1e-6);
  // Holding the light switch's lever tip between the fingers and sweeping it turns it.
  const Eigen::Vector3d tip = task.GraspPoint(S::kLightSwitch);
  task.PlaceGripper(tip, -M_PI / 2.0);
  for (int t = 0; t < 3; ++t) task.Step((Eigen::VectorXd(7) << 0, 0, 0, 0, 0, 0, 1).finished());
  CHECK(task.FingerOpenings().maxCoeff() < 0.012);
  CHECK(task.JointValue(S::kLightSwitch) == Approx(0.0).margin(0.02));
  for (int t = 0; t < 5; ++t) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
    a[0] = -0.2;  // 1 cm per step in -x: the lever swings towards negative angles
    a[6] = 1.0;
    task.Step(a);
  }
  CHECK(task.JointValue(S::kLightSwitch) < -0.39);
  CHECK(task.Completed(S::kLightSwitch));
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen kettle goal drift", "[kitchen][drift]") {
  TaskConfig config;
  config.drift = DriftConfig{"kettle_goal", 0.01, -0.02};
  Kitchen task(config);
  CHECK(task.ObservationSize() == 25);
  CHECK(task.ObservationKeys().back().name == "kettle_goal");
  task.Reset(0);
  CHECK(task.DriftTargetPosition("kettle_goal").isApprox(Eigen::Vector2d(-0.23, 0.75)));
  task.Step(task.HoldAction());
  CHECK(task.DriftTargetPosition("kettle_goal").isApprox(Eigen::Vector2d(-0.22, 0.73)));
  CHECK(task.ObservationByKey().at("kettle_goal").isApprox(Eigen::Vector3d(-0.22, 0.73, 1.62)));
  CHECK(task.SubtaskGoal(S::kKettle).head<3>().isApprox(Eigen::Vector3d(-0.22, 0.73, 1.62)));
  // Reflects inside the bounds.
  for (int t = 0; t < 40; ++t) task.Step(task.HoldAction());
  const Eigen::Vector2d g = task.DriftTargetPosition("kettle_goal");
  CHECK(g.x() >= kKitchenGoalDriftLowX);
  CHECK(g.x() <= kKitchenGoalDriftHighX);
  CHECK(g.y() >= kKitchenGoalDriftLowY);
  CHECK(g.y() <= kKitchenGoalDriftHighY);
  // State round trip, goal and completion flags included.
  task.SetJointValue(S::kMicrowave, -0.75);
  task.Step(task.HoldAction());
  const Eigen::VectorXd state = task.State();
  const Eigen::VectorXd obs = task.Observation();
  task.Reset(9);
  CHECK(task.CompletedCount() == 0);
  task.SetState(state);
  CHECK(task.Observation() == obs);
  CHECK(task.Completed(S::kMicrowave));
  CHECK(task.CompletedCount() == 1);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Kitchen episodes repeat exactly per seed", "[kitchen]") {
  Kitchen task;
  std::vector<Eigen::VectorXd> runs[2];
  for (auto& run : runs) {
    task.Reset(11);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int t = 0; t < 40; ++t) {
      Eigen::VectorXd a(7);
      for (int i = 0; i < 7; ++i) a[i] = u(rng);
      task.Step(a);
      run.push_back(task.State());
    }
  }
  REQUIRE(runs[0].size() == runs[1].size());
  for (size_t t = 0; t < runs[0].size(); ++t) CHECK(runs[0][t] == runs[1][t]);
}

}  // namespace
}  // namespace sgad
