#include "simulator/tasks/block_push/block_push.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

const Eigen::Vector2d kTarget(0.5, -0.15), kTarget2(0.5, 0.15);
const Eigen::Vector2d kEffector(0.1, 0.0);

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush interface", "[block_push]") {
  BlockPush task;
  CheckTaskShape(task, {"block_push", 10.0, 100.0, 10, 350, 2, 16, {}});
  task.Reset(4);
  const auto obs = task.ObservationByKey();
  CHECK(obs.at("block_translation") == task.BlockPose(0).head<2>());
  CHECK(obs.at("block2_orientation")[0] == std::remainder(task.BlockPose(1)[2], M_PI_2));
  CHECK(obs.at("effector_translation") == task.EffectorPosition());
  CHECK(obs.at("target2_translation") == task.TargetPosition(1));
  CHECK(task.BlocksInTargets() == 0);
  CHECK_THROWS_AS(task.BlockPose(2), std::out_of_range);
  // A block's orientation is observed modulo its quarter-turn symmetry.
  task.Place(Eigen::Vector3d(0.3, -0.1, 1.0), Eigen::Vector3d(0.3, 0.2, -2.0), kEffector, kTarget, kTarget2);
  CHECK(task.BlockPose(0)[2] == Approx(1.0));
  CHECK(task.ObservationByKey().at("block_orientation")[0] == Approx(1.0 - M_PI_2));
  CHECK(task.ObservationByKey().at("block2_orientation")[0] == Approx(-2.0 + M_PI_2));
}

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush success test on hand-placed states", "[block_push]") {
  BlockPush task;
  task.Reset(0);
  auto place = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    task.Place(Eigen::Vector3d(a.x(), a.y(), 0.3), Eigen::Vector3d(b.x(), b.y(), -0.2), kEffector,
               kTarget, kTarget2);
  };
  SECTION("both blocks in distinct targets, either assignment: p2") {
    place(kTarget + Eigen::Vector2d(0.03, 0.03), kTarget2);
    CHECK(task.BlocksInTargets() == 2);
    CHECK(task.Success());
    CHECK(task.Reward() == 1.0);
    place(kTarget2, kTarget);
    CHECK(task.Success());
  }
  SECTION("one block in a target: p1 only") {
    place(kTarget, Eigen::Vector2d(0.3, 0.0));
    CHECK(task.BlocksInTargets() == 1);
    CHECK_FALSE(task.Success());
    CHECK(task.Reward() == 0.5);
  }
  SECTION("both blocks near the same target count once") {
    place(kTarget + Eigen::Vector2d(0.0, 0.025), kTarget - Eigen::Vector2d(0.0, 0.025));
    CHECK(task.BlocksInTargets() == 1);
    CHECK_FALSE(task.Success());
  }
  SECTION("just outside the tolerance") {
    place(kTarget + Eigen::Vector2d(0.051, 0.0), kTarget2 + Eigen::Vector2d(0.0, 0.049));
    CHECK(task.BlocksInTargets() == 1);
  }
}

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush pusher is kinematic and pushes blocks", "[block_push]") {
  BlockPush task;
  task.Reset(0);
  task.Place(Eigen::Vector3d(0.3, -0.1, 0.0), Eigen::Vector3d(0.3, 0.2, 0.0), Eigen::Vector2d(0.2, -0.1),
             kTarget, kTarget2);
  // Position control: the action is where the effector target goes.
  task.Step(Eigen::Vector2d(0.22, -0.1));
  CHECK((task.EffectorPosition() - Eigen::Vector2d(0.22, -0.1)).norm() < 1e-12);
  CHECK((task.EffectorTarget() - Eigen::Vector2d(0.22, -0.1)).norm() < 1e-12);
  task.Step(Eigen::Vector2d(0.6, -0.3));  // at most 0.03 per axis and step
  CHECK((task.EffectorPosition() - Eigen::Vector2d(0.25, -0.13)).norm() < 1e-12);
  task.Step(task.HoldAction());  // stays put
  CHECK((task.EffectorPosition() - Eigen::Vector2d(0.25, -0.13)).norm() < 1e-12);
  // Push the block straight along +x through its centre: it moves along x only.
  task.Place(Eigen::Vector3d(0.3, -0.1, 0.0), Eigen::Vector3d(0.3, 0.2, 0.0), Eigen::Vector2d(0.26, -0.1),
             kTarget, kTarget2);
  for (int i = 0; i < 5; ++i) task.Step(task.EffectorTarget() + Eigen::Vector2d(0.02, 0.0));
  const Eigen::Vector3d block = task.BlockPose(0);
  CHECK(block.x() > 0.35);
  CHECK(block.y() == Approx(-0.1).margin(1e-6));
  CHECK(block.z() == Approx(0.0).margin(1e-6));
  CHECK(task.BlockPose(1) == Eigen::Vector3d(0.3, 0.2, 0.0));  // untouched
  // Pusher and block stay in contact, not interpenetrating much.
  CHECK(block.x() - task.EffectorPosition().x() ==
        Approx(kBlockPushBlockHalfSize + kBlockPushPusherRadius).margin(0.003));
}

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush blocks resist turning as if resting on their corners",
                 "[block_push]") {
  // A push 2 mm off the line through the block's centre, 8 steps of 2 cm: the block turns
  // and slides, but it stays ahead of the pusher (without the turning resistance it spun
  // by 1.26 rad and slid 29 mm sideways).
  BlockPush task;
  task.Reset(0);
  const double contact = kBlockPushBlockHalfSize + kBlockPushPusherRadius;
  task.Place(Eigen::Vector3d(0.3, -0.07, 0.0), Eigen::Vector3d(0.3, 0.2, 0.0),
             Eigen::Vector2d(0.3 - contact - 0.001, -0.068), kTarget, kTarget2);
  for (int i = 0; i < 8; ++i) task.Step(task.EffectorTarget() + Eigen::Vector2d(0.02, 0.0));
  const Eigen::Vector3d block = task.BlockPose(0);
  INFO("block moved " << (block.head<2>() - Eigen::Vector2d(0.3, -0.07)).transpose() << ", turned " << block.z());
  CHECK(std::abs(block.z()) < 0.7);
  CHECK(std::abs(block.y() + 0.07) < 0.02);
  CHECK(block.x() - 0.3 > 0.13);
}

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush actions are positions inside the workspace",
                 "[block_push]") {
  BlockPush task;
  task.Reset(0);
  CHECK(task.ActionLow() == Eigen::Vector2d(kBlockPushWorkspaceX0, kBlockPushWorkspaceY0));
  CHECK(task.ActionHigh() == Eigen::Vector2d(kBlockPushWorkspaceX1, kBlockPushWorkspaceY1));
  task.Place(Eigen::Vector3d(0.3, -0.1, 0.0), Eigen::Vector3d(0.3, 0.2, 0.0),
             Eigen::Vector2d(0.06, -0.34), kTarget, kTarget2);
  // A point outside the workspace is clipped to it; the target never leaves it.
  task.Step(Eigen::Vector2d(-1.0, -1.0));
  CHECK((task.EffectorTarget() - Eigen::Vector2d(kBlockPushWorkspaceX0, kBlockPushWorkspaceY0)).norm() <
        1e-12);
  CHECK(task.HoldAction() == task.EffectorTarget());
}

}  // namespace
}  // namespace sgad
