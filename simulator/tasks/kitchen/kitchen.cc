#include "simulator/tasks/kitchen/kitchen.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "common/check/check.h"

namespace sgad {
namespace internal {
extern const char kKitchenModelXml[];  // kitchen.xml, embedded at build time
}  // namespace internal

namespace {

constexpr std::array<const char*, kKitchenSubtaskCount> kNames = {
    "bottom_burner", "top_burner", "light_switch", "slide_cabinet",
    "hinge_cabinet", "microwave",  "kettle"};

/// The original's goals of the modelled elements (joint values; see the class comment).
constexpr std::array<double, kKitchenJointCount> kJointGoals = {-0.88, -0.92, -0.69, 0.37, 1.45, -0.75};
/// The original's kettle goal: position (m) and w x y z quaternion.
constexpr double kKettleGoalZ = 1.62;
constexpr std::array<double, 4> kKettleGoalQuat = {0.99, 0.0, 0.0, -0.06};
const Eigen::Vector2d kKettleStart(-0.269, 0.35);
const Eigen::Vector2d kKettleGoalStart(-0.23, 0.75);
constexpr double kKettleHalfHeight = 0.06;

// Workspace of the grip point (m).
const Eigen::Vector3d kGripLow(-0.9, 0.0, kKitchenMinGripHeight);
const Eigen::Vector3d kGripHigh(0.8, 1.0, 2.4);
/// Rotational inertia of the kinematic gripper base (kg m^2), so grasped objects cannot
/// turn it within a physics step (see FloatingGripper::SetBaseInertia).
constexpr double kGripperBaseInertia = 1.0;

int Index(KitchenSubtask s) { return static_cast<int>(s); }

}  // namespace

std::string KitchenSubtaskName(int i) {
  SGAD_THROW_UNLESS(i >= 0 && i < kKitchenSubtaskCount,
                    fmt::format("kitchen: sub-task index {} is not in [0, {})", i, kKitchenSubtaskCount));
  return kNames[i];
}

KitchenSubtask KitchenSubtaskFromName(const std::string& name) {
  std::string valid;
  for (int i = 0; i < kKitchenSubtaskCount; ++i) {
    if (name == kNames[i]) return static_cast<KitchenSubtask>(i);
    valid += (i ? ", " : "") + std::string(kNames[i]);
  }
  SGAD_THROW("kitchen: unknown sub-task '" + name + "'; valid sub-tasks: " + valid);
  return KitchenSubtask::kKettle;
}

Kitchen::Kitchen(const TaskConfig& config)
    : GripperTask("kitchen.xml", internal::kKitchenModelXml, config,
                  {"kitchen", kKitchenControlHz, kKitchenHorizon}, kGripLow, kGripHigh,
                  kGripperBaseInertia) {
  for (int i = 0; i < kKitchenSubtaskCount; ++i) {
    body_[i] = ObjectId(mjOBJ_BODY, kNames[i]);
    grasp_site_[i] = ObjectId(mjOBJ_SITE, std::string(kNames[i]) + "_grasp");
    if (i < kKitchenJointCount) {
      joint_id_[i] = ObjectId(mjOBJ_JOINT, kNames[i]);
      joint_qpos_[i] = model_->jnt_qposadr[joint_id_[i]];
      joint_dof_[i] = model_->jnt_dofadr[joint_id_[i]];
    }
  }
  const int kettle = ObjectId(mjOBJ_JOINT, "kettle");
  kettle_qpos_ = model_->jnt_qposadr[kettle];
  kettle_dof_ = model_->jnt_dofadr[kettle];
  goal_mocap_ = model_->body_mocapid[ObjectId(mjOBJ_BODY, "kettle_goal")];
  if (goal_mocap_ < 0) throw std::logic_error("kitchen model: the kettle goal is not a mocap body");
  CheckConfig();
}

std::vector<ObsKey> Kitchen::ObservationKeys() const {
  std::vector<ObsKey> keys = GripperObservationKeys();
  keys.push_back({"object_qpos", kKitchenJointCount});
  keys.push_back({"kettle_pose", 7});
  if (config_.drift.target == "kettle_goal") keys.push_back({"kettle_goal", 3});
  return keys;
}

Eigen::VectorXd Kitchen::Observation() const {
  const bool goal_observed = config_.drift.target == "kettle_goal";
  Eigen::VectorXd obs(goal_observed ? 25 : 22);
  const Eigen::Quaterniond qk = KettleOrientation();
  obs.head<9>() = GripperObservation();
  for (int i = 0; i < kKitchenJointCount; ++i) obs[9 + i] = data_->qpos[joint_qpos_[i]];
  obs.segment<7>(15) << KettlePosition(), qk.x(), qk.y(), qk.z(), qk.w();
  if (goal_observed) obs.tail<3>() = KettleGoal();
  return obs;
}

double Kitchen::Reward() const {
  return std::min(1.0, static_cast<double>(CompletedCount()) / kKitchenTasksForSuccess);
}

Eigen::Vector2d Kitchen::DriftTargetPosition(const std::string& target) const {
  SGAD_THROW_UNLESS(target == "kettle_goal",
                    "kitchen: unknown drift target '" + target + "'; valid targets: kettle_goal");
  return kettle_goal_;
}

Eigen::VectorXd Kitchen::SubtaskState(KitchenSubtask s) const {
  if (s != KitchenSubtask::kKettle) return Eigen::VectorXd::Constant(1, JointValue(s));
  return Eigen::Map<const Eigen::VectorXd>(data_->qpos + kettle_qpos_, 7);
}

Eigen::VectorXd Kitchen::SubtaskGoal(KitchenSubtask s) const {
  if (s != KitchenSubtask::kKettle) return Eigen::VectorXd::Constant(1, kJointGoals[Index(s)]);
  Eigen::VectorXd goal(7);
  goal << KettleGoal(), kKettleGoalQuat[0], kKettleGoalQuat[1], kKettleGoalQuat[2], kKettleGoalQuat[3];
  return goal;
}

double Kitchen::SubtaskDistance(KitchenSubtask s) const { return (SubtaskState(s) - SubtaskGoal(s)).norm(); }

int Kitchen::CompletedCount() const {
  return static_cast<int>(std::count(completed_.begin(), completed_.end(), true));
}

double Kitchen::JointValue(KitchenSubtask s) const {
  SGAD_THROW_UNLESS(s != KitchenSubtask::kKettle, "kitchen: the kettle has no joint value");
  return data_->qpos[joint_qpos_[Index(s)]];
}

Eigen::Vector3d Kitchen::GraspPoint(KitchenSubtask s) const {
  return Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * grasp_site_[Index(s)]);
}

Eigen::Vector3d Kitchen::ObjectOrigin(KitchenSubtask s) const {
  return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body_[Index(s)]);
}

Eigen::Vector3d Kitchen::HandleOutward(KitchenSubtask s) const {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(data_->xmat + 9 * body_[Index(s)]);
  return -r.col(1);
}

Eigen::Vector3d Kitchen::KettlePosition() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->qpos + kettle_qpos_);
}

Eigen::Quaterniond Kitchen::KettleOrientation() const {
  const double* q = data_->qpos + kettle_qpos_ + 3;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d Kitchen::KettleGoal() const { return {kettle_goal_.x(), kettle_goal_.y(), kKettleGoalZ}; }

void Kitchen::SetJointValue(KitchenSubtask s, double value) {
  SGAD_THROW_UNLESS(s != KitchenSubtask::kKettle, "kitchen: the kettle has no joint value");
  const int j = joint_id_[Index(s)];
  data_->qpos[joint_qpos_[Index(s)]] =
      std::clamp(value, model_->jnt_range[2 * j], model_->jnt_range[2 * j + 1]);
  data_->qvel[joint_dof_[Index(s)]] = 0.0;
  mj_forward(model_.get(), data_.get());
}

void Kitchen::PlaceKettle(const Eigen::Vector3d& position, double yaw) {
  double* q = data_->qpos + kettle_qpos_;
  const Eigen::Quaterniond qk = YawQuaternion(yaw);
  for (int i = 0; i < 3; ++i) q[i] = position[i];
  q[3] = qk.w();
  q[4] = qk.x();
  q[5] = qk.y();
  q[6] = qk.z();
  for (int i = 0; i < 6; ++i) data_->qvel[kettle_dof_ + i] = 0.0;
  mj_forward(model_.get(), data_.get());
}

void Kitchen::PlaceGripper(const Eigen::Vector3d& grip, double yaw) {
  gripper_.Open(*data_);
  gripper_.SetPose(*data_, grip, YawQuaternion(yaw));
  mju_zero(data_->qvel, model_->nv);
  mj_forward(model_.get(), data_.get());
}

void Kitchen::PlaceKettleGoal(const Eigen::Vector2d& xy) {
  kettle_goal_ = xy;
  SyncGoalMocap();
  mj_forward(model_.get(), data_.get());
}

void Kitchen::SyncGoalMocap() {
  double* p = data_->mocap_pos + 3 * goal_mocap_;
  p[0] = kettle_goal_.x();
  p[1] = kettle_goal_.y();
}

void Kitchen::UpdateCompleted() {
  for (int i = 0; i < kKitchenSubtaskCount; ++i) {
    if (!completed_[i] && SubtaskSatisfied(static_cast<KitchenSubtask>(i))) completed_[i] = true;
  }
}

void Kitchen::DoReset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  std::uniform_real_distribution<double> start(-0.02, 0.02);
  completed_.fill(false);
  kettle_goal_ = kKettleGoalStart;
  goal_drift_sign_ = Eigen::Vector2d(1.0, 1.0);
  SyncGoalMocap();
  // Every object starts closed (off) up to a small seeded jitter inside its range.
  for (int i = 0; i < kKitchenJointCount; ++i) {
    const int j = joint_id_[i];
    const double lo = model_->jnt_range[2 * j], hi = model_->jnt_range[2 * j + 1];
    const double rest = std::abs(lo) < std::abs(hi) ? lo : hi;  // the end at 0
    const double toward = rest == lo ? 1.0 : -1.0;
    data_->qpos[joint_qpos_[i]] = rest + toward * 0.02 * jitter(rng);
  }
  PlaceKettle(Eigen::Vector3d(kKettleStart.x() + start(rng), kKettleStart.y() + start(rng),
                              kKitchenCounterTop + kKettleHalfHeight),
              0.1 * start(rng) / 0.02);
  gripper_.CompensateGravity(*model_, *data_);
  PlaceGripper(Eigen::Vector3d(0.0 + start(rng), 0.35 + start(rng), 1.86 + start(rng)), 0.0);
}

void Kitchen::DoControlStep(const Eigen::VectorXd& action) {
  GripperTask::DoControlStep(action);
  UpdateCompleted();
}

void Kitchen::ApplyDrift(const std::string& target, double dx, double dy) {
  SGAD_THROW_UNLESS(target == "kettle_goal", "kitchen: unknown drift target '" + target + "'");
  kettle_goal_.x() += goal_drift_sign_.x() * dx;
  kettle_goal_.y() += goal_drift_sign_.y() * dy;
  ReflectInto(kKitchenGoalDriftLowX, kKitchenGoalDriftHighX, kettle_goal_.x(), goal_drift_sign_.x());
  ReflectInto(kKitchenGoalDriftLowY, kKitchenGoalDriftHighY, kettle_goal_.y(), goal_drift_sign_.y());
  SyncGoalMocap();
}

Eigen::VectorXd Kitchen::ExtraState() const {
  Eigen::VectorXd extra(kKitchenSubtaskCount + 4);
  for (int i = 0; i < kKitchenSubtaskCount; ++i) extra[i] = completed_[i] ? 1.0 : 0.0;
  extra.tail<4>() << kettle_goal_, goal_drift_sign_;
  return extra;
}

void Kitchen::SetExtraState(const Eigen::VectorXd& extra) {
  for (int i = 0; i < kKitchenSubtaskCount; ++i) completed_[i] = extra[i] > 0.5;
  kettle_goal_ = extra.segment<2>(kKitchenSubtaskCount);
  goal_drift_sign_ = extra.tail<2>();
  SyncGoalMocap();
}

void Kitchen::AddEnvKwargs(Json& kwargs) const {
  GripperTask::AddEnvKwargs(kwargs);
  kwargs["counter_top"] = kKitchenCounterTop;
  kwargs["bonus_thresh"] = kKitchenBonusThresh;
  kwargs["tasks_for_success"] = kKitchenTasksForSuccess;
  Json goals = Json::object();
  for (int i = 0; i < kKitchenJointCount; ++i) goals[kNames[i]] = Json::array({kJointGoals[i]});
  goals["kettle"] = Json::array({kKettleGoalStart.x(), kKettleGoalStart.y(), kKettleGoalZ,
                                 kKettleGoalQuat[0], kKettleGoalQuat[1], kKettleGoalQuat[2],
                                 kKettleGoalQuat[3]});
  kwargs["goals"] = goals;
}

}  // namespace sgad
