#include "simulator/tasks/square/square.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

const Eigen::Vector3d kAway(0.0, -0.25, 1.1);  // grip point well clear of nut and peg

/// Nut centre resting flat on the table at (x, y).
Eigen::Vector3d OnTable(double x, double y) { return {x, y, kSquareTableTop + kSquareNutHalfHeight}; }

TEST_CASE_METHOD(MujocoWarningFixture, "Square interface", "[square]") {
  Square task;
  CheckTaskShape(task, {"square", 20.0, 500.0, 25, 400, 7, 19, {"peg"}});
  CHECK(task.EndsOnSuccess());
  TaskConfig bad;
  bad.drift.target = "nut";
  CHECK_THROWS_WITH(Square(bad), Catch::Contains("valid targets: none, peg"));
  CHECK_THROWS_AS(task.DriftTargetPosition("nut"), std::invalid_argument);
  task.Reset(2);
  const auto obs = task.ObservationByKey();
  CHECK(obs.size() == 4);
  CHECK(obs.at("robot0_eef_pos").isApprox(task.GripPosition()));
  CHECK(obs.at("robot0_eef_quat").norm() == Approx(1.0));
  CHECK(obs.at("robot0_gripper_qpos").isApprox(task.FingerOpenings()));
  CHECK(obs.at("object").head<3>().isApprox(task.NutPosition()));
  CHECK(obs.at("object").segment<4>(3).norm() == Approx(1.0));
  CHECK(obs.at("object").tail<3>().isApprox(task.NutPosition() - task.GripPosition()));
  CHECK(task.HoldAction() == (Eigen::VectorXd(7) << 0, 0, 0, 0, 0, 0, -1).finished());
  const Json env_args = ParseJsonLine(task.EnvArgsJson(), "env_args");
  CHECK(env_args.at("env_name") == "square");
  CHECK(env_args.at("env_kwargs").at("peg_half_size").size() == 3);
  CHECK(env_args.at("env_kwargs").at("success_requires_release") == true);
  // The handle sticks out of the ring's +x bar; the centre of mass leans towards it.
  const Eigen::Vector3d handle_local =
      task.NutOrientation().conjugate() * (task.HandlePosition() - task.NutPosition());
  CHECK(handle_local.x() > kSquareNutOuterHalf);
  CHECK(task.NutCenterOfMass().x() > 0.0);
  CHECK(task.NutCenterOfMass().x() < 0.015);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square resets inside robosuite's ranges", "[square]") {
  Square task;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    task.Reset(seed);
    const Eigen::Vector3d n = task.NutPosition();
    CHECK(n.x() >= -0.115);
    CHECK(n.x() <= -0.11);
    CHECK(n.y() >= 0.11);
    CHECK(n.y() <= 0.225);
    CHECK(n.z() == Approx(kSquareTableTop + kSquareNutHalfHeight));
    CHECK((task.NutOrientation() * Eigen::Vector3d::UnitZ()).z() == Approx(1.0));
    CHECK(task.PegPosition() == Eigen::Vector3d(kSquarePegX, kSquarePegY, kSquareTableTop));
    CHECK(task.NutReleased());
    CHECK_FALSE(task.Success());
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square success test on hand-placed states", "[square]") {
  Square task;
  task.Reset(0);
  const Eigen::Vector3d peg = task.PegPosition();
  SECTION("resting around the peg and released: success") {
    task.Place(OnTable(peg.x(), peg.y()), 0.3, kAway);
    CHECK(task.NutOnPeg());
    CHECK(task.NutReleased());
    CHECK(task.Success());
    CHECK(task.Reward() == 1.0);
    const StepResult r = task.Step(task.HoldAction());
    CHECK(r.success);
    CHECK(r.done);
  }
  SECTION("more than 0.03 m off the peg axis in x or y: no success") {
    // (Only the test is evaluated here; these nuts would overlap the peg.)
    task.Place(OnTable(peg.x() + 0.029, peg.y() - 0.029), 0.0, kAway);
    CHECK(task.Success());
    task.Place(OnTable(peg.x() + 0.031, peg.y()), 0.0, kAway);
    CHECK_FALSE(task.NutOnPeg());
    CHECK_FALSE(task.Success());
    task.Place(OnTable(peg.x(), peg.y() - 0.031), 0.0, kAway);
    CHECK_FALSE(task.Success());
    task.Place(OnTable(peg.x() - 0.15, peg.y()), 0.0, kAway);
    CHECK_FALSE(task.Success());
    CHECK(task.Reward() == 0.0);
  }
  SECTION("around the peg but higher than table + 0.05 m: no success") {
    task.Place(Eigen::Vector3d(peg.x(), peg.y(), kSquareTableTop + 0.049), 0.0, kAway);
    CHECK(task.Success());
    task.Place(Eigen::Vector3d(peg.x(), peg.y(), kSquareTableTop + 0.051), 0.0, kAway);
    CHECK_FALSE(task.NutOnPeg());
    CHECK_FALSE(task.Success());
  }
  SECTION("around the peg but still grasped: no success until the fingers let go") {
    // The fingers start on the handle's faces (outside the ring, so fingers and palm
    // clear the peg) and squeeze it.
    const Eigen::Vector3d nut = OnTable(peg.x(), peg.y());
    task.Place(nut, 0.0, kAway);
    const Eigen::Vector3d grip = task.HandlePosition() + Eigen::Vector3d(0.0, 0.0, 0.008);
    task.Place(nut, 0.0, grip, 0.0, 0.0073);
    CHECK(task.NutOnPeg());
    CHECK_FALSE(task.NutReleased());
    CHECK_FALSE(task.Success());
    Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
    a[6] = 1.0;
    for (int i = 0; i < 5; ++i) {
      const StepResult r = task.Step(a);
      CHECK_FALSE(r.success);
      CHECK_FALSE(r.done);
    }
    CHECK(task.FingerOpenings().maxCoeff() < 0.0076);  // squeezing the 15 mm handle
    CHECK(task.NutOnPeg());
    // Open half way: released, success.
    a[6] = 0.0;
    bool success = false;
    for (int i = 0; i < 5 && !task.Done(); ++i) success = task.Step(a).success;
    CHECK(success);
    CHECK(task.NutReleased());
    CHECK(task.Done());
  }
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square grasps a bar and carries the nut by friction", "[square]") {
  Square task;
  task.Reset(0);
  const Eigen::Vector3d nut = OnTable(-0.1, 0.15);
  const Eigen::Vector3d grip = nut + Eigen::Vector3d(task.NutCenterOfMass().x(), -kSquareNutBarOffset, 0.008);
  task.Place(nut, 0.0, grip, 0.0, 0.0225);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a[6] = 1.0;
  for (int i = 0; i < 8; ++i) task.Step(a);
  const Eigen::Vector3d offset = task.NutPosition() - task.GripPosition();
  // Lift 0.2 m, carry 0.3 m sideways (away from the peg), lower 0.1 m, starting and
  // stopping abruptly at 0.01 m per control step.
  for (const Eigen::Vector3d& move : {Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, -0.3, 0),
                                      Eigen::Vector3d(0, 0, -0.1)}) {
    a.head<3>() = move.normalized() * (0.01 / kGripperMaxDeltaPos);
    for (int i = 0; i < std::lround(move.norm() / 0.01); ++i) task.Step(a);
  }
  CHECK(task.GripPosition().isApprox(grip + Eigen::Vector3d(0.0, -0.3, 0.1), 1e-9));
  CHECK((task.NutPosition() - task.GripPosition() - offset).norm() < 0.003);
  CHECK((task.NutOrientation() * Eigen::Vector3d::UnitZ()).z() > std::cos(0.03));
  CHECK_FALSE(task.NutReleased());
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square peg drift moves the peg exactly v per control step",
                 "[square][drift]") {
  TaskConfig config;
  config.drift = DriftConfig{"peg", 0.002, -0.003};
  Square task(config);
  CHECK(task.Horizon() == 400);
  task.Reset(5);
  REQUIRE(task.ObservationSize() == 22);
  const int peg_body = mj_name2id(&task.model(), mjOBJ_BODY, "peg");
  const Eigen::Vector3d nut = task.NutPosition();
  for (int t = 0; t < 30; ++t) {
    const Eigen::Vector2d before = task.DriftTargetPosition("peg");
    task.Step(task.HoldAction());
    const Eigen::Vector2d after = task.DriftTargetPosition("peg");
    CHECK((after - before - Eigen::Vector2d(0.002, -0.003)).norm() < 1e-12);
    const auto obs = task.ObservationByKey();
    CHECK(obs.at("peg_pos") == Eigen::Vector3d(after.x(), after.y(), kSquareTableTop + kSquarePegTop));
    // The simulated peg body moved with it.
    CHECK(task.data().xpos[3 * peg_body] == Approx(after.x()));
    CHECK(task.data().xpos[3 * peg_body + 1] == Approx(after.y()));
  }
  CHECK((task.NutPosition() - nut).norm() < 1e-3);  // the resting nut is left alone
  // Keep going: x reflects at 0.30 m after 35 steps, y at -0.20 m after 100.
  for (int t = 0; t < 90; ++t) task.Step(task.HoldAction());
  const Eigen::Vector2d p = task.DriftTargetPosition("peg");
  CHECK(p.x() == Approx(kSquarePegDriftHighX - (0.002 * 120 - (kSquarePegDriftHighX - kSquarePegX))));
  CHECK(p.y() == Approx(kSquarePegDriftLowY + (0.003 * 120 - (kSquarePegY - kSquarePegDriftLowY))));
  // Steps far wider than the bounds still land inside them.
  TaskConfig fast;
  fast.drift = DriftConfig{"peg", 1.5, -1.0};
  Square wild(fast);
  wild.Reset(1);
  for (int t = 0; t < 10; ++t) {
    wild.Step(wild.HoldAction());
    const Eigen::Vector2d q = wild.DriftTargetPosition("peg");
    CHECK(q.x() >= kSquarePegDriftLowX);
    CHECK(q.x() <= kSquarePegDriftHighX);
    CHECK(q.y() >= kSquarePegDriftLowY);
    CHECK(q.y() <= kSquarePegDriftHighY);
  }
  CheckData(task.data());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Square is deterministic per seed and restores states", "[square]") {
  TaskConfig config;
  config.drift = DriftConfig{"peg", 0.001, 0.002};
  Eigen::VectorXd act = Eigen::VectorXd::Zero(7);
  act << 0.3, 0.1, -0.4, 0.1, 0.0, 0.2, 1.0;
  CheckDeterministicAndRestores<Square>(config, act, [](const Square& a, const Square& c) {
    CHECK(c.DriftTargetPosition("peg") == a.DriftTargetPosition("peg"));
  });
}

}  // namespace
}  // namespace sgad
