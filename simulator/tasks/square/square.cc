#include "simulator/tasks/square/square.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace sgad {
namespace internal {
extern const char kSquareModelXml[];  // square.xml, embedded at build time
}  // namespace internal

namespace {

// Workspace of the grip point (m).
const Eigen::Vector3d kGripLow(-0.35, -0.35, kSquareMinGripHeight);
const Eigen::Vector3d kGripHigh(0.35, 0.35, 1.3);

}  // namespace

Square::Square(const TaskConfig& config)
    : GripperTask("square.xml", internal::kSquareModelXml, config,
                  {"square", kSquareControlHz, kSquareHorizon}, kGripLow, kGripHigh,
                  kSquareGripperBaseInertia) {
  nut_body_ = ObjectId(mjOBJ_BODY, "nut");
  nut_qpos_ = model_->jnt_qposadr[ObjectId(mjOBJ_JOINT, "nut")];
  handle_site_ = ObjectId(mjOBJ_SITE, "handle");
  peg_mocap_ = model_->body_mocapid[ObjectId(mjOBJ_BODY, "peg")];
  if (peg_mocap_ < 0) throw std::logic_error("square model: the peg is not a mocap body");
  const char* gripper_bodies[3] = {"gripper", "finger_left", "finger_right"};
  for (int i = 0; i < 3; ++i) gripper_bodies_[i] = ObjectId(mjOBJ_BODY, gripper_bodies[i]);
  CheckConfig();
}

std::vector<ObsKey> Square::ObservationKeys() const {
  std::vector<ObsKey> keys = GripperObservationKeys();
  keys.push_back({"object", 10});
  if (config_.drift.target == "peg") keys.push_back({"peg_pos", 3});
  return keys;
}

Eigen::VectorXd Square::Observation() const {
  const Eigen::Vector3d grip = GripPosition(), nut = NutPosition();
  const Eigen::Quaterniond qn = NutOrientation();
  const bool peg_observed = config_.drift.target == "peg";
  Eigen::VectorXd obs(peg_observed ? 22 : 19);
  obs.head<19>() << GripperObservation(), nut, qn.x(), qn.y(), qn.z(), qn.w(), nut - grip;
  if (peg_observed) obs.tail<3>() << peg_, kSquareTableTop + kSquarePegTop;
  return obs;
}

bool Square::Success() const { return NutOnPeg() && NutReleased(); }

bool Square::NutOnPeg() const {
  const Eigen::Vector3d nut = NutPosition();
  return std::abs(nut.x() - peg_.x()) < kSquareSuccessXY &&
         std::abs(nut.y() - peg_.y()) < kSquareSuccessXY &&
         nut.z() < kSquareTableTop + kSquareSuccessHeight;
}

bool Square::NutReleased() const {
  for (int i = 0; i < data_->ncon; ++i) {
    const int b1 = model_->geom_bodyid[data_->contact[i].geom1];
    const int b2 = model_->geom_bodyid[data_->contact[i].geom2];
    const int other = b1 == nut_body_ ? b2 : (b2 == nut_body_ ? b1 : -1);
    for (const int g : gripper_bodies_) {
      if (other == g) return false;
    }
  }
  return true;
}

Eigen::Vector2d Square::DriftTargetPosition(const std::string& target) const {
  if (target == "peg") return peg_;
  throw std::invalid_argument("square: unknown drift target '" + target + "'; valid targets: peg");
}

Eigen::Vector3d Square::NutPosition() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->qpos + nut_qpos_);
}

Eigen::Quaterniond Square::NutOrientation() const {
  const double* q = data_->qpos + nut_qpos_ + 3;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d Square::NutCenterOfMass() const {
  return Eigen::Map<const Eigen::Vector3d>(model_->body_ipos + 3 * nut_body_);
}

Eigen::Vector3d Square::HandlePosition() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * handle_site_);
}

Eigen::Vector3d Square::PegPosition() const { return {peg_.x(), peg_.y(), kSquareTableTop}; }

void Square::SyncPegMocap() {
  double* p = data_->mocap_pos + 3 * peg_mocap_;
  p[0] = peg_.x();
  p[1] = peg_.y();
}

void Square::PlacePeg(const Eigen::Vector2d& xy) {
  peg_ = xy;
  SyncPegMocap();
  mj_forward(model_.get(), data_.get());
}

void Square::Place(const Eigen::Vector3d& nut, double nut_yaw, const Eigen::Vector3d& grip,
                   double grip_yaw, double fingers) {
  double* q = data_->qpos + nut_qpos_;
  const Eigen::Quaterniond qn = YawQuaternion(nut_yaw);
  for (int i = 0; i < 3; ++i) q[i] = nut[i];
  q[3] = qn.w();
  q[4] = qn.x();
  q[5] = qn.y();
  q[6] = qn.z();
  gripper_.SetFingers(*data_, fingers);
  mju_zero(data_->qvel, model_->nv);
  gripper_.SetPose(*data_, grip, YawQuaternion(grip_yaw));
  SyncPegMocap();
  mj_forward(model_.get(), data_.get());
}

void Square::DoReset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(-0.115, -0.11);
  std::uniform_real_distribution<double> y(0.11, 0.225);
  std::uniform_real_distribution<double> yaw(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> start(-0.02, 0.02);
  peg_ = Eigen::Vector2d(kSquarePegX, kSquarePegY);
  peg_drift_sign_ = Eigen::Vector2d(1.0, 1.0);
  const Eigen::Vector3d nut(x(rng), y(rng), kSquareTableTop + kSquareNutHalfHeight);
  const double nut_yaw = yaw(rng);
  const Eigen::Vector3d grip(-0.1 + start(rng), start(rng), 1.0 + start(rng));
  gripper_.CompensateGravity(*model_, *data_);
  Place(nut, nut_yaw, grip);
}

void Square::ApplyDrift(const std::string& target, double dx, double dy) {
  if (target != "peg") throw std::invalid_argument("square: unknown drift target '" + target + "'");
  peg_.x() += peg_drift_sign_.x() * dx;
  peg_.y() += peg_drift_sign_.y() * dy;
  ReflectInto(kSquarePegDriftLowX, kSquarePegDriftHighX, peg_.x(), peg_drift_sign_.x());
  ReflectInto(kSquarePegDriftLowY, kSquarePegDriftHighY, peg_.y(), peg_drift_sign_.y());
  SyncPegMocap();
}

Eigen::VectorXd Square::ExtraState() const {
  Eigen::VectorXd extra(4);
  extra << peg_, peg_drift_sign_;
  return extra;
}

void Square::SetExtraState(const Eigen::VectorXd& extra) {
  peg_ = extra.head<2>();
  peg_drift_sign_ = extra.tail<2>();
  SyncPegMocap();
}

void Square::AddEnvKwargs(Json& kwargs) const {
  GripperTask::AddEnvKwargs(kwargs);
  kwargs["table_top"] = kSquareTableTop;
  kwargs["peg_xy"] = {kSquarePegX, kSquarePegY};
  kwargs["peg_half_size"] = {kSquarePegHalfSize, kSquarePegHalfSize, 0.1};
  kwargs["success_xy"] = kSquareSuccessXY;
  kwargs["success_height"] = kSquareSuccessHeight;
  kwargs["success_requires_release"] = true;
}

}  // namespace sgad
