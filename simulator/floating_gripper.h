#pragma once

// The kinematic floating parallel gripper of the robomimic-like tasks (Lift, Square,
// Kitchen): models/floating_gripper_body.xml and models/floating_gripper_actuators.xml,
// and GripperTask, the part those tasks share.

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "simulator/task.h"

namespace sgad {

/// Limits and scales of the OSC_POSE-like gripper actions.
inline constexpr double kGripperMaxDeltaPos = 0.05;  ///< action 1.0 moves the grip point this far (m)
inline constexpr double kGripperMaxDeltaRot = 0.5;   ///< action 1.0 rotates this far (rad)
inline constexpr double kGripperFingerOpen = 0.045;  ///< finger opening (each side) when open (m)
/// The gripper's MJCF fragments by file name, for LoadModelFromStrings().
std::map<std::string, std::string> FloatingGripperModelFiles();

/// Views of one model's floating gripper: joint addresses, and the OSC-like control
/// step. Holds no pointers to the model or data; const methods are thread-safe.
class FloatingGripper {
 public:
  /// Looks up the gripper's joints and actuators in `model`; throws std::logic_error if
  /// they are missing.
  explicit FloatingGripper(const mjModel& model);

  /// Grip point (between the fingertips) position (m).
  Eigen::Vector3d Position(const mjData& data) const;
  /// Gripper orientation.
  Eigen::Quaterniond Orientation(const mjData& data) const;
  /// Finger openings (m, each side; 0 closed).
  Eigen::Vector2d Fingers(const mjData& data) const;
  /// Gripper command in [-1, 1] that reproduces the current finger command.
  double Command(const mjData& data) const;
  /// Sets the base pose (velocities untouched).
  void SetPose(mjData& data, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const;
  /// Opens the fingers instantly (position and command).
  void Open(mjData& data) const;
  /// Sets both fingers' opening (m each side, clamped to [0, kGripperFingerOpen]) and
  /// their position command to `opening` instantly.
  void SetFingers(mjData& data, double opening) const;
  /// Yaw (rad) of the gripper's x axis projected on the horizontal plane.
  double Yaw(const mjData& data) const;
  /// Gravity compensation: sets the base's applied force (mjData::xfrc_applied) to the
  /// weight of the whole gripper (base and fingers, N) pointing up, so gravity does not
  /// accelerate the kinematic base within a physics step, where its fingers' friction
  /// would drag a grasped object down with it. Lasts until mj_resetData clears it.
  void CompensateGravity(const mjModel& model, mjData& data) const;
  /// Sets the base's rotational inertia to `inertia` (kg m^2 about each principal axis)
  /// and recomputes the model's derived constants (mj_setConst with `data`). A light
  /// base turns a little under a grasped object's torque within each physics step, and
  /// restoring its pose afterwards lets the object creep out of the fingers; a large
  /// inertia keeps the kinematic base rigid within the step. Not thread-safe for `model`.
  void SetBaseInertia(mjModel& model, mjData& data, double inertia) const;

  /// One control step of a 7-D action in [-1, 1]: grip-point delta (x kMaxDeltaPos,
  /// clamped to [low, high]), world-frame axis-angle delta (x kMaxDeltaRot), gripper
  /// (-1 open, +1 close). Interpolates the base pose over `substeps` calls of
  /// `physics_step`, setting the free joint's velocity before each and the exact pose
  /// after, so the base is kinematic yet drags grasped objects by friction.
  void ControlStep(const mjModel& model, mjData& data, const Eigen::VectorXd& action,
                   const Eigen::Vector3d& low, const Eigen::Vector3d& high, int substeps,
                   const std::function<void()>& physics_step) const;

 private:
  int body_ = 0;
  int qpos_ = 0;
  int dof_ = 0;
  int finger_qpos_[2] = {0, 0};
  int finger_ctrl_[2] = {0, 0};
};

/// The 7-D gripper action for a grip-point displacement `delta` (m), a world-frame
/// rotation vector `rotation` (axis times angle, rad) and gripper command `grip`: the
/// first two scaled by 1 / kGripperMaxDeltaPos and 1 / kGripperMaxDeltaRot and clipped to
/// [-1, 1]. Thread-safe.
Eigen::VectorXd GripperAction(const Eigen::Vector3d& delta, const Eigen::Vector3d& rotation,
                              double grip);
/// The world-frame rotation from orientation `current` to fingers down at yaw `yaw`
/// (rad), with its angle in [0, pi]. Thread-safe.
Eigen::AngleAxisd TurnToYaw(const Eigen::Quaterniond& current, double yaw);

/// The quaternion of a rotation by `yaw` (rad) about the world z axis. Thread-safe.
Eigen::Quaterniond YawQuaternion(double yaw);

/// Reflects `v` into [lo, hi] like a point bouncing between the bounds, flipping `sign`
/// at every bounce (any number of them, for displacements wider than the interval).
/// Thread-safe.
void ReflectInto(double lo, double hi, double& v, double& sign);

/// The grip-point position and orientation that the 7-D delta action `action` (see
/// FloatingGripper::ControlStep) leads to from `p0`, `q0`: the position clamped to
/// [`low`, `high`], the rotation applied in the world frame. Thread-safe.
std::pair<Eigen::Vector3d, Eigen::Quaterniond> DeltaGoal(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0,
                                                         const Eigen::VectorXd& action, const Eigen::Vector3d& low,
                                                         const Eigen::Vector3d& high);

/// The 6-D rotation representation of `q`: the first two columns of its rotation
/// matrix (the gripper's x and y axes in the world frame), continuous over all
/// orientations, unlike an axis-angle vector near a half turn. Thread-safe.
Eigen::Matrix<double, 6, 1> Rotation6d(const Eigen::Quaterniond& q);
/// The rotation made from `r6` by Gram-Schmidt: its x axis along `r6`'s first column, its
/// y axis in the plane of both (the first column's direction is kept exactly); false when
/// either column has a norm below 1e-6 (or is not finite) or the two are parallel.
/// Thread-safe.
bool RotationFrom6d(const Eigen::Matrix<double, 6, 1>& r6, Eigen::Quaterniond* q);

/// A task whose robot is the floating gripper: loads the task's MJCF model together
/// with the gripper's fragments, and implements what such tasks share: the actions, the
/// hold action, the gripper's observation keys, the control step inside the grip-point
/// workspace and a sparse default reward. Two controls (TaskConfig::control):
/// - "delta" (the default): the 7-D OSC_POSE-like action in [-1, 1] of
///   FloatingGripper::ControlStep;
/// - "position": 10-D, the grip point's goal (3, m, clipped to the workspace), the goal
///   orientation as Rotation6d() (6) and the gripper command (1, -1 open, +1 close). Each
///   step moves towards the goal by at most what a delta action can (kGripperMaxDeltaPos
///   per axis, kGripperMaxDeltaRot per rotation-vector component), so both controls
///   drive the same motions; an orientation that RotationFrom6d() rejects keeps the
///   current one.
/// Not thread-safe (one instance per thread).
class GripperTask : public Task {
 public:
  Eigen::VectorXd ActionLow() const override;
  Eigen::VectorXd ActionHigh() const override;
  /// No motion; keeps the gripper's current finger command.
  Eigen::VectorXd HoldAction() const override;
  /// HoldAction() as a 7-D delta action.
  Eigen::VectorXd DeltaHoldAction() const;
  /// The action, in this task's control, that does what the 7-D delta action `delta`
  /// does from the current state (itself under "delta"). Experts plan deltas and command
  /// through this. Throws std::invalid_argument if `delta` has not 7 entries.
  Eigen::VectorXd CommandFromDelta(const Eigen::VectorXd& delta) const;
  /// The 7-D delta action that a position-control `action` (10-D) executes from the
  /// current state. Throws std::invalid_argument if `action` has not 10 entries.
  Eigen::VectorXd DeltaFromPosition(const Eigen::VectorXd& action) const;
  /// Sparse: 1 on success, else 0.
  double Reward() const override { return Success() ? 1.0 : 0.0; }

  /// Grip point (between the fingertips) position (m).
  Eigen::Vector3d GripPosition() const { return gripper_.Position(*data_); }
  /// Gripper orientation.
  Eigen::Quaterniond GripOrientation() const { return gripper_.Orientation(*data_); }
  /// Finger openings (m, each side; 0 closed).
  Eigen::Vector2d FingerOpenings() const { return gripper_.Fingers(*data_); }

 protected:
  /// Compiles `model_xml` (file name `model_file`, which may include the gripper's
  /// fragments) and looks up the gripper. `grip_low`, `grip_high` bound the grip point
  /// (m). A `base_inertia` > 0 is set as the gripper base's rotational inertia (kg m^2,
  /// see FloatingGripper::SetBaseInertia). Throws on a bad config or model.
  GripperTask(const std::string& model_file, const char* model_xml, const TaskConfig& config,
              TaskTraits traits, const Eigen::Vector3d& grip_low,
              const Eigen::Vector3d& grip_high, double base_inertia = 0.0);

  /// The gripper's observation keys: "robot0_eef_pos" (3), "robot0_eef_quat" (4),
  /// "robot0_gripper_qpos" (2); a task appends its own.
  static std::vector<ObsKey> GripperObservationKeys();
  /// The entries of GripperObservationKeys(): grip position (m), orientation (x y z w),
  /// finger openings (m).
  Eigen::Matrix<double, 9, 1> GripperObservation() const;
  /// The gripper's control step (clipped to the workspace), then mj_forward.
  void DoControlStep(const Eigen::VectorXd& action) override;
  /// Adds the units and the controller to env_kwargs; a task adds its own constants.
  void AddEnvKwargs(Json& kwargs) const override;

  FloatingGripper gripper_;  ///< the model's gripper

 private:
  Eigen::Vector3d grip_low_;
  Eigen::Vector3d grip_high_;
};

}  // namespace sgad
