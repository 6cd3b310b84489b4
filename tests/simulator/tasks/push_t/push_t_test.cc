#include "simulator/tasks/push_t/push_t.h"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

/// `pose` moved by (dx, dy) expressed in its own frame.
Pose2 ShiftLocal(const Pose2& pose, double dx, double dy) {
  const Eigen::Vector2d p = pose.Apply({dx, dy});
  return Pose2{p.x(), p.y(), pose.theta};
}

TEST_CASE("PushT coverage geometry", "[push_t]") {
  const Pose2 goal = PushTDefaultGoal();
  CHECK(IntersectionArea(PushTShape(goal), PushTShape(goal)) == Approx(kPushTGoalArea));
  SECTION("identical pose covers fully") { CHECK(PushTCoverage(goal, goal) == Approx(1.0)); }
  SECTION("disjoint poses cover nothing") {
    CHECK(PushTCoverage(Pose2{50, 50, 0.3}, goal) == 0.0);
    CHECK(PushTCoverage(ShiftLocal(goal, 121.0, 0.0), goal) == 0.0);
  }
  SECTION("a translation along the T's local x loses 120 mm^2 per mm") {
    // Bar (120-d)*30 + stem (30-d)*90 = 6300 - 120 d for 0 <= d <= 30.
    for (double d : {0.5, 3.0, 10.0, 25.0}) {
      CHECK(PushTCoverage(ShiftLocal(goal, d, 0.0), goal) == Approx(1.0 - 120.0 * d / 6300.0));
      CHECK(PushTCoverage(ShiftLocal(goal, -d, 0.0), goal) == Approx(1.0 - 120.0 * d / 6300.0));
    }
  }
  SECTION("a translation along the T's local y loses 120 mm^2 per mm") {
    // Bar 120*(30-d) + stem 30*(90-d) + shifted bar over the stem's base 30*d.
    for (double d : {1.0, 7.5, 29.0}) {
      CHECK(PushTCoverage(ShiftLocal(goal, 0.0, d), goal) == Approx(1.0 - 120.0 * d / 6300.0));
    }
  }
  SECTION("a world-axis translation of an axis-aligned T") {
    const Pose2 g{256, 256, 0.0};
    // Shift by (dx, dy), both in (0, 30): the bar overlap (120-dx)(30-dy), the stem
    // (30-dx)(90-dy), and the shifted bar over the stem's base 30*dy (the bar is wide).
    const double dx = 4.0, dy = 6.0;
    const double expected = (120 - dx) * (30 - dy) + (30 - dx) * (90 - dy) + 30 * dy;
    CHECK(PushTCoverage(Pose2{256 + dx, 256 + dy, 0.0}, g) == Approx(expected / 6300.0));
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT interface", "[push_t]") {
  PushT task;
  CheckTaskShape(task, {"push_t", 10.0, 100.0, 10, 300, 2, 20, {"goal", "block"}});
  task.Reset(3);
  const auto obs = task.ObservationByKey();
  REQUIRE(obs.size() == 2);
  CHECK(obs.at("agent_pos").isApprox(task.AgentPosition()));
  const std::vector<Eigen::Vector2d> local = PushTLocalKeypoints();
  REQUIRE(local.size() == 9);
  for (size_t i = 0; i < local.size(); ++i) {
    CHECK(obs.at("keypoint").segment<2>(2 * i).isApprox(task.BlockPose().Apply(local[i])));
  }
  CHECK(task.HoldAction().isApprox(task.AgentPosition()));
  CHECK(task.State().size() == 1 + 5 + 5 + 5);
  const Json env_args = ParseJsonLine(task.EnvArgsJson(), "env_args");
  CHECK(env_args.at("env_name") == "push_t");
  CHECK(env_args.at("type") == 2);
  CHECK(env_args.at("env_kwargs").at("units") == "mm");
  CHECK(env_args.at("env_kwargs").at("drift").at("target") == "none");
  CHECK_THROWS_AS(task.Step(Eigen::Vector3d::Zero()), std::invalid_argument);
  CHECK_THROWS_AS(task.Step(Eigen::Vector2d(NAN, 1.0)), std::invalid_argument);
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT model matches the coverage geometry", "[push_t]") {
  PushT task;
  const mjModel& m = task.model();
  const int bar = mj_name2id(&m, mjOBJ_GEOM, "block_bar");
  const int stem = mj_name2id(&m, mjOBJ_GEOM, "block_stem");
  const int agent = mj_name2id(&m, mjOBJ_GEOM, "agent");
  REQUIRE(bar >= 0);
  REQUIRE(stem >= 0);
  CHECK(m.geom_size[3 * bar] == 60.0);
  CHECK(m.geom_size[3 * bar + 1] == 15.0);
  CHECK(m.geom_pos[3 * bar + 1] == 15.0);
  CHECK(m.geom_size[3 * stem] == 15.0);
  CHECK(m.geom_size[3 * stem + 1] == 45.0);
  CHECK(m.geom_pos[3 * stem + 1] == 75.0);
  CHECK(m.geom_size[3 * agent] == kPushTAgentRadius);
  CHECK(m.geom_condim[bar] == 1);  // frictionless
  const int block = mj_name2id(&m, mjOBJ_BODY, "block");
  CHECK(m.body_mass[block] == Approx(1.0));
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT success test on hand-placed states", "[push_t]") {
  PushT task;
  task.Reset(0);
  const Pose2 goal = PushTDefaultGoal();
  const Eigen::Vector2d far(20.0, 480.0);
  SECTION("the block on the goal succeeds") {
    task.Place(goal, far, goal);
    CHECK(task.Coverage() == Approx(1.0));
    CHECK(task.Success());
    CHECK(task.Reward() == 1.0);
  }
  SECTION("a 2 mm offset still succeeds (coverage 0.962)") {
    task.Place(ShiftLocal(goal, 2.0, 0.0), far, goal);
    CHECK(task.Success());
  }
  SECTION("a 10 mm offset fails, with reward coverage / 0.95") {
    task.Place(ShiftLocal(goal, 10.0, 0.0), far, goal);
    CHECK_FALSE(task.Success());
    CHECK(task.Reward() == Approx((1.0 - 1200.0 / 6300.0) / 0.95));
  }
  SECTION("a 5 degree rotation fails") {
    task.Place(Pose2{goal.x, goal.y, goal.theta + 5.0 * M_PI / 180.0}, far, goal);
    CHECK_FALSE(task.Success());
  }
  SECTION("the episode ends on success") {
    task.Place(goal, far, goal);
    const StepResult r = task.Step(far);
    CHECK(r.success);
    CHECK(r.done);
    CHECK(task.Done());
    CHECK_THROWS_AS(task.Step(far), std::logic_error);
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT agent follows the PD law and is kinematic", "[push_t]") {
  PushT task;
  task.Reset(0);
  const Pose2 goal = PushTDefaultGoal();
  // Axis-aligned T with its bar's bottom edge at y = 200, centred on x = 256.
  const Pose2 block{256.0, 200.0, 0.0};
  const Eigen::Vector2d start(256.0, 150.0);
  task.Place(block, start, goal);
  // Free flight first: one control step towards a target 20 mm away. Semi-implicit Euler
  // of acc = 100 (target - p) - 20 v over 10 steps of 10 ms, computed here directly.
  Eigen::Vector2d p = start, v = Eigen::Vector2d::Zero();
  const Eigen::Vector2d target(256.0, 170.0);
  for (int i = 0; i < 10; ++i) {
    v += 0.01 * (100.0 * (target - p) - 20.0 * v);
    p += 0.01 * v;
  }
  task.Step(target);
  CHECK((task.AgentPosition() - p).norm() < 1e-9);
  // Now push straight up through the COM line: the frictionless block translates along y
  // without rotating, the agent's motion is unaffected by the contact (kinematic), and
  // the block is at rest after each step (quasi-static).
  task.Place(block, task.AgentPosition(), goal);  // agent at rest again
  PushT free_task;
  free_task.Reset(0);
  free_task.Place(Pose2{100.0, 400.0, 0.0}, task.AgentPosition(), goal);
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector2d push(256.0, 240.0);
    task.Step(push);
    free_task.Step(push);
    CHECK((task.AgentPosition() - free_task.AgentPosition()).norm() < 1e-9);
  }
  const Pose2 moved = task.BlockPose();
  CHECK(moved.y - 200.0 > 15.0);             // it was pushed
  CHECK(moved.x == Approx(256.0).margin(1e-6));  // no sideways motion
  CHECK(moved.theta == Approx(0.0).margin(1e-6));
  // Agent disk rests against the bar's bottom edge (allowing MuJoCo's soft contact).
  CHECK(task.AgentPosition().y() + kPushTAgentRadius == Approx(moved.y).margin(3.0));
  const Eigen::VectorXd state = task.State();
  CHECK(state.segment(1 + 5, 3).norm() == 0.0);  // block velocities are zero
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT drift moves its target exactly v per control step",
                 "[push_t][drift]") {
  const Pose2 goal = PushTDefaultGoal();
  SECTION("block drift (the reference's dynamic PushT)") {
    TaskConfig config;
    config.drift = DriftConfig{"block", 1.5, 1.5};
    PushT task(config);
    CHECK(task.Horizon() == 400);
    task.Reset(5);
    task.Place(Pose2{150.0, 150.0, 0.2}, Eigen::Vector2d(450.0, 450.0), goal);
    for (int t = 0; t < 20; ++t) {
      const Eigen::Vector2d before = task.DriftTargetPosition("block");
      task.Step(task.HoldAction());
      CHECK((task.DriftTargetPosition("block") - before - Eigen::Vector2d(1.5, 1.5)).norm() < 1e-9);
    }
    CHECK(task.BlockPose().theta == Approx(0.2));
    CHECK(task.DriftTargetPosition("goal") == Eigen::Vector2d(goal.x, goal.y));
  }
  SECTION("goal drift is observed and reflects at its bounds") {
    TaskConfig config;
    config.drift = DriftConfig{"goal", 1.0, -1.5};
    PushT task(config);
    task.Reset(5);
    REQUIRE(task.ObservationSize() == 23);
    task.Place(Pose2{100.0, 400.0, 0.0}, Eigen::Vector2d(450.0, 60.0), goal);
    for (int t = 0; t < 40; ++t) {
      const Eigen::Vector2d before = task.DriftTargetPosition("goal");
      task.Step(task.HoldAction());
      CHECK((task.DriftTargetPosition("goal") - before - Eigen::Vector2d(1.0, -1.5)).norm() < 1e-9);
      const auto obs = task.ObservationByKey();
      CHECK(obs.at("goal_pose").head<2>() == task.DriftTargetPosition("goal"));
      CHECK(obs.at("goal_pose")[2] == goal.theta);
    }
    // Keep going: y reaches the lower bound (156) after ~67 steps and comes back up.
    for (int t = 0; t < 120; ++t) task.Step(task.HoldAction());
    const Eigen::Vector2d g = task.DriftTargetPosition("goal");
    CHECK(g.y() >= kPushTGoalDriftMin);
    CHECK(g.x() <= kPushTGoalDriftMax);
    CHECK(g.y() == Approx(kPushTGoalDriftMin + (1.5 * 160 - (256 - kPushTGoalDriftMin))));
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT is deterministic per seed and restores states",
                 "[push_t]") {
  TaskConfig config;
  config.drift = DriftConfig{"goal", 1.0, 1.0};
  auto run = [&](uint64_t seed, std::vector<Eigen::VectorXd>* states) {
    PushT task(config);
    task.Reset(seed);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> u(0.0, 512.0);
    for (int t = 0; t < 50 && !task.Done(); ++t) {
      states->push_back(task.State());
      task.Step(Eigen::Vector2d(u(rng), u(rng)));
    }
  };
  std::vector<Eigen::VectorXd> a, b, c;
  run(9, &a);
  run(9, &b);
  run(10, &c);
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) CHECK(a[i] == b[i]);
  CHECK(a[0] != c[0]);

  // SetState(State()) reproduces the continuation exactly.
  PushT x(config), y(config);
  x.Reset(4);
  y.Reset(77);
  for (int t = 0; t < 5; ++t) x.Step(Eigen::Vector2d(300.0, 300.0));
  y.SetState(x.State());
  CHECK(y.Observation() == x.Observation());
  for (int t = 0; t < 5; ++t) {
    x.Step(Eigen::Vector2d(200.0, 250.0));
    y.Step(Eigen::Vector2d(200.0, 250.0));
  }
  CHECK(x.State().tail(x.State().size() - 1) == y.State().tail(y.State().size() - 1));
  CHECK_THROWS_AS(y.SetState(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST_CASE_METHOD(MujocoWarningFixture, "PushT resets inside the reference's ranges", "[push_t]") {
  PushT task;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    task.Reset(seed);
    const Eigen::Vector2d a = task.AgentPosition();
    const Pose2 b = task.BlockPose();
    CHECK((a.array() >= 50.0).all());
    CHECK((a.array() <= 450.0).all());
    CHECK(b.x >= 100.0);
    CHECK(b.x <= 400.0);
    CHECK(std::abs(b.theta) <= M_PI);
    CHECK_FALSE(task.Success());
    CHECK(task.StepCount() == 0);
  }
}

}  // namespace
}  // namespace sgad
