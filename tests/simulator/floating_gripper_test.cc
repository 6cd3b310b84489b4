#include "simulator/floating_gripper.h"

#include <cmath>
#include <random>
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

TEST_CASE("The 6-D rotation representation round-trips every orientation", "[floating_gripper]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Matrix<double, 6, 1> r6 = Rotation6d(q);
    CHECK(r6.head<3>().norm() == Approx(1.0));
    CHECK(std::abs(r6.head<3>().dot(r6.tail<3>())) < 1e-12);
    Eigen::Quaterniond back;
    REQUIRE(RotationFrom6d(r6, &back));
    CHECK(back.angularDistance(q) < 1e-9);
    // Scaled columns, and a second one skewed within their plane, give the same rotation.
    Eigen::Matrix<double, 6, 1> skewed = r6;
    skewed.head<3>() *= 3.0;
    skewed.tail<3>() = 0.5 * r6.tail<3>() + 0.2 * r6.head<3>();
    REQUIRE(RotationFrom6d(skewed, &back));
    CHECK(back.angularDistance(q) < 1e-9);
  }
  // The fingers-down orientation, a half turn (where a rotation vector flips), is fine.
  const Eigen::Quaterniond down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  Eigen::Quaterniond back;
  REQUIRE(RotationFrom6d(Rotation6d(down), &back));
  CHECK(back.angularDistance(down) < 1e-12);
  Eigen::Matrix<double, 6, 1> bad = Eigen::Matrix<double, 6, 1>::Zero();
  CHECK_FALSE(RotationFrom6d(bad, &back));  // no columns
  bad << 1, 0, 0, 2, 0, 0;
  CHECK_FALSE(RotationFrom6d(bad, &back));  // parallel columns
  bad << 1, 0, 0, std::nan(""), 0, 0;
  CHECK_FALSE(RotationFrom6d(bad, &back));
}

TEST_CASE_METHOD(MujocoWarningFixture, "FloatingGripper needs the gripper model", "[floating_gripper]") {
  MjModelPtr model = LoadModelFromString("<mujoco><worldbody><geom type='plane' size='1 1 0.1'/></worldbody></mujoco>");
  CHECK_THROWS_AS(FloatingGripper(*model), std::logic_error);
}

}  // namespace
}  // namespace sgad
