#include "simulator/floating_gripper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {
namespace internal {
extern const char kFloatingGripperBodyXml[];       // models/floating_gripper_body.xml
extern const char kFloatingGripperActuatorsXml[];  // models/floating_gripper_actuators.xml
}  // namespace internal

std::map<std::string, std::string> FloatingGripperModelFiles() {
  return {{"floating_gripper_body.xml", internal::kFloatingGripperBodyXml},
          {"floating_gripper_actuators.xml", internal::kFloatingGripperActuatorsXml}};
}

namespace {
int Id(const mjModel& m, mjtObj type, const char* name) {
  return ModelObjectId(m, type, name, "floating gripper model");
}
}  // namespace

FloatingGripper::FloatingGripper(const mjModel& model) {
  const int base = Id(model, mjOBJ_JOINT, "gripper");
  if (model.jnt_type[base] != mjJNT_FREE) throw std::logic_error("floating gripper: base is not free");
  body_ = model.jnt_bodyid[base];
  qpos_ = model.jnt_qposadr[base];
  dof_ = model.jnt_dofadr[base];
  const char* fingers[2] = {"finger_left", "finger_right"};
  for (int i = 0; i < 2; ++i) {
    finger_qpos_[i] = model.jnt_qposadr[Id(model, mjOBJ_JOINT, fingers[i])];
    finger_ctrl_[i] = Id(model, mjOBJ_ACTUATOR, fingers[i]);
  }
}

Eigen::Vector3d FloatingGripper::Position(const mjData& data) const {
  return Eigen::Map<const Eigen::Vector3d>(data.qpos + qpos_);
}

Eigen::Quaterniond FloatingGripper::Orientation(const mjData& data) const {
  const double* q = data.qpos + qpos_ + 3;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector2d FloatingGripper::Fingers(const mjData& data) const {
  return {data.qpos[finger_qpos_[0]], data.qpos[finger_qpos_[1]]};
}

double FloatingGripper::Command(const mjData& data) const {
  return 1.0 - 2.0 * data.ctrl[finger_ctrl_[0]] / kGripperFingerOpen;
}

double FloatingGripper::Yaw(const mjData& data) const {
  const Eigen::Vector3d x = Orientation(data) * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

void FloatingGripper::CompensateGravity(const mjModel& model, mjData& data) const {
  const double mass = model.body_subtreemass[body_];
  for (int i = 0; i < 3; ++i) data.xfrc_applied[6 * body_ + i] = -mass * model.opt.gravity[i];
}

void FloatingGripper::SetBaseInertia(mjModel& model, mjData& data, double inertia) const {
  if (!(inertia > 0.0)) throw std::invalid_argument("floating gripper: base inertia must be positive");
  for (int i = 0; i < 3; ++i) model.body_inertia[3 * body_ + i] = inertia;
  mj_setConst(&model, &data);
}

void FloatingGripper::SetPose(mjData& data, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const {
  double* pos = data.qpos + qpos_;
  const Eigen::Quaterniond n = q.normalized();
  for (int i = 0; i < 3; ++i) pos[i] = p[i];
  pos[3] = n.w();
  pos[4] = n.x();
  pos[5] = n.y();
  pos[6] = n.z();
}

void FloatingGripper::Open(mjData& data) const { SetFingers(data, kGripperFingerOpen); }

void FloatingGripper::SetFingers(mjData& data, double opening) const {
  const double q = std::clamp(opening, 0.0, kGripperFingerOpen);
  for (int i = 0; i < 2; ++i) {
    data.qpos[finger_qpos_[i]] = q;
    data.ctrl[finger_ctrl_[i]] = q;
  }
}

void FloatingGripper::ControlStep(const mjModel& model, mjData& data, const Eigen::VectorXd& action,
                                  const Eigen::Vector3d& low, const Eigen::Vector3d& high,
                                  int substeps, const std::function<void()>& physics_step) const {
  if (action.size() != 7) throw std::invalid_argument("floating gripper: action must have 7 entries");
  const Eigen::Vector3d p0 = Position(data);
  const Eigen::Quaterniond q0 = Orientation(data);
  const auto [p1, q1] = DeltaGoal(p0, q0, action, low, high);
  const double finger = 0.5 * kGripperFingerOpen * (1.0 - action[6]);
  for (int i = 0; i < 2; ++i) data.ctrl[finger_ctrl_[i]] = finger;
  const double dt = model.opt.timestep;
  double* v = data.qvel + dof_;
  for (int s = 1; s <= substeps; ++s) {
    const double alpha = static_cast<double>(s) / substeps;
    const Eigen::Vector3d p = p0 + alpha * (p1 - p0);
    const Eigen::Quaterniond q = q0.slerp(alpha, q1);
    // Free-joint velocity: linear in the world frame, angular in the body frame.
    const Eigen::Vector3d linear = (p - Position(data)) / dt;
    const Eigen::AngleAxisd turn(Orientation(data).conjugate() * q);
    const Eigen::Vector3d angular = turn.axis() * (std::remainder(turn.angle(), 2.0 * M_PI) / dt);
    for (int i = 0; i < 3; ++i) {
      v[i] = linear[i];
      v[3 + i] = angular[i];
    }
    physics_step();
    SetPose(data, p, q);
    for (int i = 0; i < 3; ++i) {
      v[i] = linear[i];
      v[3 + i] = angular[i];
    }
  }
  for (int i = 0; i < 6; ++i) v[i] = 0.0;
}

std::pair<Eigen::Vector3d, Eigen::Quaterniond> DeltaGoal(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0,
                                                         const Eigen::VectorXd& action, const Eigen::Vector3d& low,
                                                         const Eigen::Vector3d& high) {
  const Eigen::Vector3d p1 = (p0 + kGripperMaxDeltaPos * action.head<3>()).cwiseMax(low).cwiseMin(high);
  const Eigen::Vector3d rot = kGripperMaxDeltaRot * action.segment<3>(3);
  const double angle = rot.norm();
  const Eigen::Quaterniond q1 =
      angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, rot / angle)) * q0 : q0;
  return {p1, q1};
}

Eigen::VectorXd GripperAction(const Eigen::Vector3d& delta, const Eigen::Vector3d& rotation,
                              double grip) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a.head<3>() = (delta / kGripperMaxDeltaPos).cwiseMax(-1.0).cwiseMin(1.0);
  a.segment<3>(3) = (rotation / kGripperMaxDeltaRot).cwiseMax(-1.0).cwiseMin(1.0);
  a[6] = grip;
  return a;
}

Eigen::AngleAxisd TurnToYaw(const Eigen::Quaterniond& current, double yaw) {
  const Eigen::Quaterniond desired(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::AngleAxisd error(desired * current.conjugate());
  double angle = error.angle();
  Eigen::Vector3d axis = error.axis();
  if (angle > M_PI) {
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return Eigen::AngleAxisd(angle, axis);
}

Eigen::Quaterniond YawQuaternion(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

void ReflectInto(double lo, double hi, double& v, double& sign) {
  while (v > hi || v < lo) {
    v = v > hi ? 2.0 * hi - v : 2.0 * lo - v;
    sign = -sign;
  }
}

GripperTask::GripperTask(const std::string& model_file, const char* model_xml,
                         const TaskConfig& config, TaskTraits traits,
                         const Eigen::Vector3d& grip_low, const Eigen::Vector3d& grip_high,
                         double base_inertia)
    : Task(LoadModelFromStrings(model_file,
                                [&] {
                                  std::map<std::string, std::string> files =
                                      FloatingGripperModelFiles();
                                  files[model_file] = model_xml;
                                  return files;
                                }()),
           config, std::move(traits)),
      gripper_(*model_),
      grip_low_(grip_low),
      grip_high_(grip_high) {
  if (base_inertia > 0.0) gripper_.SetBaseInertia(*model_, *data_, base_inertia);
}

Eigen::Matrix<double, 6, 1> Rotation6d(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  Eigen::Matrix<double, 6, 1> out;
  out << r.col(0), r.col(1);
  return out;
}

bool RotationFrom6d(const Eigen::Matrix<double, 6, 1>& r6, Eigen::Quaterniond* q) {
  const Eigen::Vector3d a = r6.head<3>(), b = r6.tail<3>();
  if (!(a.norm() >= 1e-6) || !(b.norm() >= 1e-6)) return false;
  const Eigen::Vector3d x = a.normalized();
  const Eigen::Vector3d y_raw = b - x.dot(b) * x;
  if (!(y_raw.norm() >= 1e-6 * b.norm())) return false;
  const Eigen::Vector3d y = y_raw.normalized();
  Eigen::Matrix3d r;
  r << x, y, x.cross(y);
  *q = Eigen::Quaterniond(r).normalized();
  return true;
}

Eigen::VectorXd GripperTask::ActionLow() const {
  if (Control() == "delta") return Eigen::VectorXd::Constant(7, -1.0);
  Eigen::VectorXd low = Eigen::VectorXd::Constant(10, -1.0);
  low.head<3>() = grip_low_;
  return low;
}

Eigen::VectorXd GripperTask::ActionHigh() const {
  if (Control() == "delta") return Eigen::VectorXd::Constant(7, 1.0);
  Eigen::VectorXd high = Eigen::VectorXd::Constant(10, 1.0);
  high.head<3>() = grip_high_;
  return high;
}

Eigen::VectorXd GripperTask::HoldAction() const { return CommandFromDelta(DeltaHoldAction()); }

Eigen::VectorXd GripperTask::DeltaHoldAction() const {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a[6] = gripper_.Command(*data_);
  return a;
}

Eigen::VectorXd GripperTask::CommandFromDelta(const Eigen::VectorXd& delta) const {
  if (delta.size() != 7) throw std::invalid_argument("gripper task: a delta action has 7 entries");
  if (Control() == "delta") return delta;
  const auto [p1, q1] = DeltaGoal(GripPosition(), GripOrientation(), delta, grip_low_, grip_high_);
  Eigen::VectorXd a(10);
  a << p1, Rotation6d(q1), delta[6];
  return a;
}

Eigen::VectorXd GripperTask::DeltaFromPosition(const Eigen::VectorXd& action) const {
  if (action.size() != 10) throw std::invalid_argument("gripper task: a position action has 10 entries");
  const Eigen::Vector3d p0 = GripPosition();
  const Eigen::Quaterniond q0 = GripOrientation();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(7);
  const Eigen::Vector3d goal = action.head<3>().cwiseMax(grip_low_).cwiseMin(grip_high_);
  d.head<3>() = ((goal - p0) / kGripperMaxDeltaPos).cwiseMax(-1.0).cwiseMin(1.0);
  Eigen::Quaterniond q1;
  if (RotationFrom6d(action.segment<6>(3), &q1)) {
    // Eigen takes the short way round: the angle is in [0, pi].
    const Eigen::AngleAxisd turn(q1 * q0.conjugate());
    d.segment<3>(3) = (turn.axis() * turn.angle() / kGripperMaxDeltaRot).cwiseMax(-1.0).cwiseMin(1.0);
  }
  d[6] = action[9];
  return d;
}

std::vector<ObsKey> GripperTask::GripperObservationKeys() {
  return {{"robot0_eef_pos", 3}, {"robot0_eef_quat", 4}, {"robot0_gripper_qpos", 2}};
}

Eigen::Matrix<double, 9, 1> GripperTask::GripperObservation() const {
  const Eigen::Quaterniond q = GripOrientation();
  Eigen::Matrix<double, 9, 1> obs;
  obs << GripPosition(), q.x(), q.y(), q.z(), q.w(), FingerOpenings();
  return obs;
}

void GripperTask::DoControlStep(const Eigen::VectorXd& action) {
  gripper_.ControlStep(*model_, *data_, Control() == "delta" ? action : DeltaFromPosition(action),
                       grip_low_, grip_high_, Substeps(), [this] { PhysicsStep(); });
  mj_forward(model_.get(), data_.get());
}

void GripperTask::AddEnvKwargs(Json& kwargs) const {
  kwargs["units"] = "m";
  kwargs["controller"] = "OSC_POSE-like floating gripper";
}

}  // namespace sgad
