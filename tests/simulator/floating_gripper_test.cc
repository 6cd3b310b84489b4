#include "simulator/floating_gripper.h"

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "simulator/mujoco_model.h"
#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

/// The shared gripper alone above a floor.
MjModelPtr GripperModel() {
  std::map<std::string, std::string> files = FloatingGripperModelFiles();
  files["world.xml"] = R"(<mujoco><option timestep="0.002"/><worldbody>
      <geom type="plane" size="1 1 0.1"/><include file="floating_gripper_body.xml"/>
    </worldbody><include file="floating_gripper_actuators.xml"/></mujoco>)";
  return LoadModelFromStrings("world.xml", files);
}

TEST_CASE_METHOD(MujocoWarningFixture, "FloatingGripper follows OSC-like actions kinematically",
                 "[floating_gripper]") {
  MjModelPtr model = GripperModel();
  MjDataPtr data = MakeData(*model);
  const FloatingGripper gripper(*model);
  gripper.SetPose(*data, Eigen::Vector3d(0.1, 0.0, 0.5), Eigen::Quaterniond::Identity());
  gripper.Open(*data);
  mj_forward(model.get(), data.get());
  CHECK(gripper.Command(*data) == Approx(-1.0));
  Eigen::VectorXd a(7);
  a << 1.0, 0.0, -0.5, 0.0, 0.0, -1.0, 1.0;
  int steps = 0;
  gripper.ControlStep(*model, *data, a, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0),
                      25, [&] {
                        mj_step(model.get(), data.get());
                        ++steps;
                      });
  CHECK(steps == 25);
  // Gravity does not move the kinematic base: it lands exactly on the target.
  CHECK((gripper.Position(*data) - Eigen::Vector3d(0.15, 0.0, 0.475)).norm() < 1e-12);
  CHECK(gripper.Yaw(*data) == Approx(-0.5));
  CHECK(gripper.Command(*data) == Approx(1.0));
  CHECK(gripper.Fingers(*data).maxCoeff() < kGripperFingerOpen);  // closing
  // The workspace bounds clamp the target.
  a << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0;
  gripper.ControlStep(*model, *data, a, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d(0.16, 1.0, 1.0),
                      25, [&] { mj_step(model.get(), data.get()); });
  CHECK(gripper.Position(*data).x() == Approx(0.16));
  CheckData(*data);
  CHECK_THROWS_AS(gripper.ControlStep(*model, *data, Eigen::VectorXd::Zero(3), Eigen::Vector3d::Zero(),
                                      Eigen::Vector3d::Ones(), 1, [] {}),
                  std::invalid_argument);
}

TEST_CASE_METHOD(MujocoWarningFixture, "FloatingGripper gravity compensation, base inertia and fingers",
                 "[floating_gripper]") {
  MjModelPtr model = GripperModel();
  MjDataPtr data = MakeData(*model);
  const FloatingGripper gripper(*model);
  gripper.SetPose(*data, Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Quaterniond::Identity());
  gripper.SetFingers(*data, 0.02);
  CHECK(gripper.Fingers(*data) == Eigen::Vector2d(0.02, 0.02));
  CHECK(gripper.Command(*data) == Approx(1.0 - 2.0 * 0.02 / kGripperFingerOpen));
  gripper.SetFingers(*data, 1.0);
  CHECK(gripper.Fingers(*data) == Eigen::Vector2d::Constant(kGripperFingerOpen));
  // Left alone, the compensated gripper hovers (it would fall 0.05 m in 0.1 s otherwise).
  gripper.CompensateGravity(*model, *data);
  for (int i = 0; i < 50; ++i) mj_step(model.get(), data.get());
  CHECK(std::abs(gripper.Position(*data).z() - 0.5) < 1e-6);
  const int base = mj_name2id(model.get(), mjOBJ_BODY, "gripper");
  gripper.SetBaseInertia(*model, *data, 2.0);
  CHECK(model->body_inertia[3 * base + 1] == 2.0);
  CHECK_THROWS_AS(gripper.SetBaseInertia(*model, *data, 0.0), std::invalid_argument);
  CheckData(*data);
}

TEST_CASE_METHOD(MujocoWarningFixture, "FloatingGripper needs the gripper model", "[floating_gripper]") {
  MjModelPtr model = LoadModelFromString("<mujoco><worldbody><geom type='plane' size='1 1 0.1'/></worldbody></mujoco>");
  CHECK_THROWS_AS(FloatingGripper(*model), std::logic_error);
}

}  // namespace
}  // namespace sgad
