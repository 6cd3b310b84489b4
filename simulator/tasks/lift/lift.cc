#include "simulator/tasks/lift/lift.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace sgad {
namespace internal {
extern const char kLiftModelXml[];  // lift.xml, embedded at build time
}  // namespace internal

namespace {

// Workspace of the grip point (m).
const Eigen::Vector3d kGripLow(-0.35, -0.35, kLiftMinGripHeight);
const Eigen::Vector3d kGripHigh(0.35, 0.35, 1.3);

}  // namespace

Lift::Lift(const TaskConfig& config)
    : GripperTask("lift.xml", internal::kLiftModelXml, config,
                  {"lift", kLiftControlHz, kLiftHorizon}, kGripLow, kGripHigh) {
  cube_body_ = ObjectId(mjOBJ_BODY, "cube");
  cube_geom_ = ObjectId(mjOBJ_GEOM, "cube");
  cube_qpos_ = model_->jnt_qposadr[ObjectId(mjOBJ_JOINT, "cube")];
  const double h = model_->geom_size[3 * cube_geom_];
  cube_density_ = model_->body_mass[cube_body_] / std::pow(2.0 * h, 3);
  CheckConfig();
}

std::vector<ObsKey> Lift::ObservationKeys() const {
  std::vector<ObsKey> keys = GripperObservationKeys();
  keys.push_back({"object", 10});
  return keys;
}

Eigen::VectorXd Lift::Observation() const {
  const Eigen::Vector3d grip = GripPosition(), cube = CubePosition();
  const Eigen::Quaterniond qc = CubeOrientation();
  Eigen::VectorXd obs(19);
  obs << GripperObservation(), cube, qc.x(), qc.y(), qc.z(), qc.w(), cube - grip;
  return obs;
}

bool Lift::Success() const { return CubePosition().z() > kLiftTableTop + kLiftSuccessHeight; }

Eigen::Vector3d Lift::CubePosition() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->qpos + cube_qpos_);
}

Eigen::Quaterniond Lift::CubeOrientation() const {
  const double* q = data_->qpos + cube_qpos_ + 3;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

void Lift::SetCubeHalfSize(double h) {
  cube_half_size_ = h;
  for (int i = 0; i < 3; ++i) model_->geom_size[3 * cube_geom_ + i] = h;
  model_->geom_rbound[cube_geom_] = std::sqrt(3.0) * h;
  const double mass = cube_density_ * std::pow(2.0 * h, 3);
  model_->body_mass[cube_body_] = mass;
  for (int i = 0; i < 3; ++i) model_->body_inertia[3 * cube_body_ + i] = mass * (2.0 * h) * (2.0 * h) / 6.0;
}

void Lift::Place(const Eigen::Vector3d& cube, double cube_yaw, const Eigen::Vector3d& grip) {
  double* q = data_->qpos + cube_qpos_;
  for (int i = 0; i < 3; ++i) q[i] = cube[i];
  q[3] = std::cos(0.5 * cube_yaw);
  q[4] = 0.0;
  q[5] = 0.0;
  q[6] = std::sin(0.5 * cube_yaw);
  gripper_.Open(*data_);
  mju_zero(data_->qvel, model_->nv);
  gripper_.SetPose(*data_, grip, GripOrientation());
  mj_forward(model_.get(), data_.get());
}

void Lift::DoReset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> size(0.020, 0.022);
  std::uniform_real_distribution<double> xy(-0.03, 0.03);
  std::uniform_real_distribution<double> yaw(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> start(-0.02, 0.02);
  SetCubeHalfSize(size(rng));
  const Eigen::Vector3d cube(xy(rng), xy(rng), kLiftTableTop + cube_half_size_);
  const double cube_yaw = yaw(rng);
  gripper_.SetPose(*data_, Eigen::Vector3d(-0.1 + start(rng), start(rng), 1.0 + start(rng)),
                   Eigen::Quaterniond::Identity());
  Place(cube, cube_yaw, GripPosition());
}

Eigen::VectorXd Lift::ExtraState() const { return Eigen::VectorXd::Constant(1, cube_half_size_); }

void Lift::SetExtraState(const Eigen::VectorXd& extra) { SetCubeHalfSize(extra[0]); }

void Lift::AddEnvKwargs(Json& kwargs) const {
  GripperTask::AddEnvKwargs(kwargs);
  kwargs["table_top"] = kLiftTableTop;
  kwargs["success_height"] = kLiftSuccessHeight;
}

}  // namespace sgad
