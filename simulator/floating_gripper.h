#pragma once

// The kinematic floating parallel gripper of the robomimic-like tasks (Lift, Square):
// models/floating_gripper_body.xml and models/floating_gripper_actuators.xml.

#include <functional>
#include <map>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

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

}  // namespace sgad
