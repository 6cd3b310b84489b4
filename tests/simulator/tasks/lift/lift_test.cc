#include "simulator/tasks/lift/lift.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

TEST_CASE_METHOD(MujocoWarningFixture, "Lift interface", "[lift]") {
  Lift task;
  CheckTaskShape(task, {"lift", 20.0, 500.0, 25, 400, 7, 19, {}});
  TaskConfig bad;
  bad.drift.target = "cube";
  CHECK_THROWS_WITH(Lift(bad), Catch::Contains("valid targets: none"));
  task.Reset(2);
  const auto obs = task.ObservationByKey();
  CHECK(obs.at("robot0_eef_pos").isApprox(task.GripPosition()));
  CHECK(obs.at("object").head<3>().isApprox(task.CubePosition()));
  CHECK(obs.at("object").tail<3>().isApprox(task.CubePosition() - task.GripPosition()));
  CHECK(obs.at("robot0_eef_quat").norm() == Approx(1.0));
  CHECK(task.HoldAction() == (Eigen::VectorXd(7) << 0, 0, 0, 0, 0, 0, -1).finished());
}

TEST_CASE_METHOD(MujocoWarningFixture, "Lift resets inside robosuite's ranges", "[lift]") {
  Lift task;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    task.Reset(seed);
    const double h = task.CubeHalfSize();
    CHECK(h >= 0.020);
    CHECK(h <= 0.022);
    const Eigen::Vector3d c = task.CubePosition();
    CHECK(std::abs(c.x()) <= 0.03);
    CHECK(std::abs(c.y()) <= 0.03);
    CHECK(c.z() == Approx(kLiftTableTop + h));
    CHECK_FALSE(task.Success());
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "Lift success test on hand-placed states", "[lift]") {
  Lift task;
  task.Reset(0);
  const Eigen::Vector3d away(0.2, 0.2, 1.1);
  task.Place(Eigen::Vector3d(0, 0, kLiftTableTop + task.CubeHalfSize()), 0.3, away);
  CHECK_FALSE(task.Success());
  CHECK(task.Reward() == 0.0);
  task.Place(Eigen::Vector3d(0, 0, kLiftTableTop + 0.039), 0.3, away);
  CHECK_FALSE(task.Success());
  task.Place(Eigen::Vector3d(0, 0, kLiftTableTop + 0.041), 0.3, away);
  CHECK(task.Success());
  CHECK(task.Reward() == 1.0);
  // Success ends the episode, as robomimic's demos do (the cube falls ~1.2 cm in a step).
  task.Place(Eigen::Vector3d(0, 0, kLiftTableTop + 0.06), 0.3, away);
  const StepResult r = task.Step(task.HoldAction());
  CHECK(r.success);
  CHECK(r.done);
}

TEST_CASE_METHOD(MujocoWarningFixture, "Lift actions move the kinematic gripper exactly", "[lift]") {
  Lift task;
  task.Reset(1);
  const Eigen::Vector3d p0 = task.GripPosition();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a << 0.5, -1.0, 0.2, 0.0, 0.0, 1.0, -1.0;
  task.Step(a);
  CHECK((task.GripPosition() - (p0 + 0.05 * Eigen::Vector3d(0.5, -1.0, 0.2))).norm() < 1e-9);
  const Eigen::Vector3d x = task.GripOrientation() * Eigen::Vector3d::UnitX();
  CHECK(std::atan2(x.y(), x.x()) == Approx(0.5));
  // Actions beyond [-1, 1] are clipped.
  a << 4.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0;
  const Eigen::Vector3d p1 = task.GripPosition();
  task.Step(a);
  CHECK(task.GripPosition().x() == Approx(p1.x() + 0.05));
  // The gripper command closes and opens the fingers.
  a.setZero();
  a[6] = 1.0;
  for (int i = 0; i < 5; ++i) task.Step(a);
  CHECK(task.FingerOpenings().maxCoeff() < 0.002);
  a[6] = -1.0;
  for (int i = 0; i < 5; ++i) task.Step(a);
  CHECK(task.FingerOpenings().minCoeff() > kGripperFingerOpen - 0.002);
  // The grip point never goes below the table clearance.
  a.setZero();
  a[2] = -1.0;
  for (int i = 0; i < 10; ++i) task.Step(a);
  CHECK(task.GripPosition().z() == Approx(kLiftMinGripHeight));
}

TEST_CASE_METHOD(MujocoWarningFixture, "Lift under position control moves as its delta actions do",
                 "[lift]") {
  TaskConfig config;
  config.control = "position";
  Lift position(config);
  Lift delta;
  CHECK(delta.Control() == "delta");
  CHECK(position.Control() == "position");
  REQUIRE(position.ActionLow().size() == 10);
  CHECK(position.ActionLow().tail<7>() == Eigen::VectorXd::Constant(7, -1.0));
  CHECK(position.ActionHigh().tail<7>() == Eigen::VectorXd::Constant(7, 1.0));
  CHECK((position.ActionHigh().head<3>() - position.ActionLow().head<3>()).minCoeff() > 0.0);
  position.Reset(4);
  delta.Reset(4);
  // Every delta action, commanded as the pose it leads to, lands where the delta lands.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 30; ++t) {
    Eigen::VectorXd a(7);
    for (int k = 0; k < 7; ++k) a[k] = u(rng);
    const Eigen::VectorXd command = position.CommandFromDelta(a);
    REQUIRE(command.size() == 10);
    CHECK((position.DeltaFromPosition(command) - a).cwiseAbs().maxCoeff() < 1e-9);
    position.Step(command);
    delta.Step(a);
    CHECK((position.GripPosition() - delta.GripPosition()).norm() < 1e-9);
    CHECK(position.GripOrientation().angularDistance(delta.GripOrientation()) < 1e-9);
    // The commanded goal is the pose reached (each is within one step's reach).
    CHECK((position.GripPosition() - command.head<3>()).norm() < 1e-9);
    CHECK((Rotation6d(position.GripOrientation()) - command.segment<6>(3)).norm() < 1e-9);
  }
  // A hand-made goal: 0.3 rad more yaw about the world z axis, 1 cm higher.
  {
    const Eigen::Vector3d p = position.GripPosition();
    const Eigen::Quaterniond q = position.GripOrientation();
    const Eigen::Quaterniond turned = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) * q;
    Eigen::VectorXd goal(10);
    goal << p + Eigen::Vector3d(0.0, 0.0, 0.01), Rotation6d(turned), -1.0;
    position.Step(goal);
    CHECK((position.GripPosition() - (p + Eigen::Vector3d(0.0, 0.0, 0.01))).norm() < 1e-9);
    CHECK(position.GripOrientation().angularDistance(turned) < 1e-9);
    const Eigen::Vector3d x0 = q * Eigen::Vector3d::UnitX(), x1 = position.GripOrientation() * Eigen::Vector3d::UnitX();
    CHECK(std::remainder(std::atan2(x1.y(), x1.x()) - std::atan2(x0.y(), x0.x()), 2.0 * M_PI) == Approx(0.3));
  }
  // A goal far away is reached at the delta's speed limit, and the hold action holds.
  const Eigen::Vector3d p0 = position.GripPosition();
  Eigen::VectorXd far = position.HoldAction();
  far[0] += 1.0;
  position.Step(far);
  CHECK(position.GripPosition().x() == Approx(std::min(p0.x() + kGripperMaxDeltaPos, position.ActionHigh()[0])));
  const Eigen::Vector3d p1 = position.GripPosition();
  const Eigen::Quaterniond q1 = position.GripOrientation();
  position.Step(position.HoldAction());
  CHECK((position.GripPosition() - p1).norm() < 1e-9);
  CHECK(position.GripOrientation().angularDistance(q1) < 1e-9);
  // A degenerate orientation keeps the current one.
  Eigen::VectorXd degenerate = position.HoldAction();
  degenerate.segment<6>(3).setZero();
  position.Step(degenerate);
  CHECK(position.GripOrientation().angularDistance(q1) < 1e-9);
  CHECK_THROWS_WITH(position.DeltaFromPosition(Eigen::VectorXd::Zero(7)), Catch::Contains("10 entries"));
  TaskConfig bad;
  bad.control = "velocity";
  CHECK_THROWS_WITH(Lift(bad), Catch::Contains("control 'velocity'") && Catch::Contains("valid controls: delta, position"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "Lift is deterministic per seed and restores states", "[lift]") {
  Eigen::VectorXd act = Eigen::VectorXd::Zero(7);
  act << 0.3, 0.1, -0.4, 0.1, 0.0, 0.2, 1.0;
  CheckDeterministicAndRestores<Lift>(TaskConfig{}, act, [](const Lift& a, const Lift& c) {
    CHECK(c.CubeHalfSize() == a.CubeHalfSize());
  });
}

}  // namespace
}  // namespace sgad
