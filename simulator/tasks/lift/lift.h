#pragma once

// Lift (robosuite Lift) with a floating parallel gripper instead of a Panda arm, in
// metres: pick the cube up from the table.

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/floating_gripper.h"
#include "simulator/task.h"

namespace sgad {

/// Lift constants (DESIGN §3), in m, s and rad.
inline constexpr double kLiftTableTop = 0.8;          ///< table surface height
inline constexpr double kLiftSuccessHeight = 0.04;    ///< cube centre above the table for success
inline constexpr double kLiftControlHz = 20.0;        ///< control rate
inline constexpr int kLiftHorizon = 400;              ///< control steps per episode
inline constexpr double kLiftMinGripHeight = 0.818;   ///< lowest grip point (fingertips clear the table)

/// The Lift task. Action under the default delta control (7, in [-1, 1]; GripperTask for
/// "position"): grip-point delta position (x 0.05 m), delta
/// rotation as a world-frame axis-angle vector (x 0.5 rad), gripper (-1 open, +1 close),
/// like robosuite's OSC_POSE controller; the floating gripper is kinematic (the cube
/// cannot push it) and reaches each target exactly. Observation (19): "robot0_eef_pos" (3), "robot0_eef_quat" (4,
/// x y z w), "robot0_gripper_qpos" (2), "object" (cube pos 3, cube quat 4, gripper-to-
/// cube 3). Sparse reward: 1 on success (cube centre 0.04 m above the table). No drift
/// targets. State extras: the cube half size (1). Not thread-safe.
class Lift : public GripperTask {
 public:
  /// Builds the task from its embedded MJCF model. Throws on a bad config.
  explicit Lift(const TaskConfig& config = {});

  std::vector<ObsKey> ObservationKeys() const override;
  Eigen::VectorXd Observation() const override;
  bool Success() const override;

  /// Cube centre (m).
  Eigen::Vector3d CubePosition() const;
  /// Cube orientation.
  Eigen::Quaterniond CubeOrientation() const;
  /// Cube half size of this episode (m).
  double CubeHalfSize() const { return cube_half_size_; }
  /// Places the cube (resting orientation yaw, rad) and gripper, fingers open; for tests.
  void Place(const Eigen::Vector3d& cube, double cube_yaw, const Eigen::Vector3d& grip);

 protected:
  void DoReset(std::mt19937_64& rng) override;
  Eigen::VectorXd ExtraState() const override;
  void SetExtraState(const Eigen::VectorXd& extra) override;
  void AddEnvKwargs(Json& kwargs) const override;

 private:
  void SetCubeHalfSize(double h);

  int cube_qpos_ = 0;
  int cube_body_ = 0;
  int cube_geom_ = 0;
  double cube_density_ = 0.0;
  double cube_half_size_ = 0.02;
};

}  // namespace sgad
