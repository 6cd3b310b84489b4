#pragma once

// Square (robosuite NutAssemblySquare) with a floating parallel gripper instead of a Panda
// arm, in metres: pick the square nut up and drop it over the square peg.

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/floating_gripper.h"
#include "simulator/task.h"

namespace sgad {

/// Square constants (DESIGN §3), in m, s and rad.
inline constexpr double kSquareTableTop = 0.8;          ///< table surface height
inline constexpr double kSquareControlHz = 20.0;        ///< control rate
inline constexpr int kSquareHorizon = 400;              ///< control steps per episode
inline constexpr double kSquareMinGripHeight = 0.818;   ///< lowest grip point (fingertips clear the table)
inline constexpr double kSquarePegX = 0.23;             ///< peg axis x at reset
inline constexpr double kSquarePegY = 0.10;             ///< peg axis y at reset
inline constexpr double kSquarePegHalfSize = 0.016;     ///< peg half-size in x and y
inline constexpr double kSquarePegTop = 0.15;           ///< peg top above the table
inline constexpr double kSquareSuccessXY = 0.03;        ///< nut centre within this of the peg axis in x and in y
inline constexpr double kSquareSuccessHeight = 0.05;    ///< nut centre below table top + this
inline constexpr double kSquareNutHalfHeight = 0.01;    ///< half-height of the nut's bars
inline constexpr double kSquareNutOuterHalf = 0.0435;   ///< half of the nut's outer side (0.087 m)
inline constexpr double kSquareNutHoleHalf = 0.0285;    ///< half of the nut's square hole (0.057 m)
inline constexpr double kSquareNutBarOffset = 0.036;    ///< ring centre to each bar's centre line
/// Rotational inertia given to the kinematic gripper base (kg m^2): about 2000 times the
/// shared model's, so a grasped nut cannot turn it within a physics step (see
/// FloatingGripper::SetBaseInertia).
inline constexpr double kSquareGripperBaseInertia = 1.0;
/// Peg drift keeps the peg axis inside [low, high] in x and y (reflecting at the bounds),
/// on the table and away from where the nut starts.
inline constexpr double kSquarePegDriftLowX = 0.05;
inline constexpr double kSquarePegDriftHighX = 0.30;    ///< see kSquarePegDriftLowX
inline constexpr double kSquarePegDriftLowY = -0.20;    ///< see kSquarePegDriftLowX
inline constexpr double kSquarePegDriftHighY = 0.25;    ///< see kSquarePegDriftLowX

/// The Square task. The nut (body origin at the ring centre) starts flat on the table at
/// x in [-0.115, -0.11], y in [0.11, 0.225] with a uniform random yaw; the peg stands at
/// (0.23, 0.10). Action under the default delta control (7, in [-1, 1]; GripperTask for
/// "position"): the Lift action, i.e. grip-point delta position
/// (x 0.05 m), world-frame axis-angle delta (x 0.5 rad), gripper (-1 open, +1 close);
/// the floating gripper is kinematic and reaches each target exactly, and holds the nut
/// only by contact friction. Observation (19, or 22 with peg drift): "robot0_eef_pos"
/// (3), "robot0_eef_quat" (4, x y z w), "robot0_gripper_qpos" (2), "object" (nut pos 3,
/// nut quat 4 x y z w, gripper-to-nut 3: nut pos minus eef pos), and "peg_pos" (peg axis
/// x, y and top z; 3) when the drift target is "peg". Success (robosuite's on-peg test
/// plus release): the nut centre is within 0.03 m of the peg axis in x and in y, lower
/// than table top + 0.05 m, and no gripper geom (palm or finger) touches any nut geom.
/// Sparse reward: 1 on success; the score is the max reward (robomimic's success rate);
/// the episode ends on success. Drift target "peg": the peg moves by the configured
/// velocity per control step, reflecting inside the kSquarePegDrift* bounds. State
/// extras: peg x, y and the drift direction signs (4). Not thread-safe.
class Square : public GripperTask {
 public:
  /// Builds the task from its embedded MJCF model. Throws on a bad config.
  explicit Square(const TaskConfig& config = {});

  std::vector<ObsKey> ObservationKeys() const override;
  Eigen::VectorXd Observation() const override;
  /// NutOnPeg() and NutReleased().
  bool Success() const override;
  /// (x, y) of the peg axis (m) for target "peg"; throws std::invalid_argument otherwise.
  Eigen::Vector2d DriftTargetPosition(const std::string& target) const override;

  /// robosuite's on-peg test: nut centre within 0.03 m of the peg axis in x and in y and
  /// below table top + 0.05 m.
  bool NutOnPeg() const;
  /// True when no geom of the gripper (palm, fingers) is in contact with a nut geom in
  /// the current mjData contact list.
  bool NutReleased() const;

  /// Nut ring centre (m).
  Eigen::Vector3d NutPosition() const;
  /// Nut orientation.
  Eigen::Quaterniond NutOrientation() const;
  /// The nut's centre of mass in its body frame (m; off-centre towards the handle).
  Eigen::Vector3d NutCenterOfMass() const;
  /// Handle centre (m).
  Eigen::Vector3d HandlePosition() const;
  /// Peg axis position at the table top (m).
  Eigen::Vector3d PegPosition() const;

  /// Places the nut (flat, yaw `nut_yaw` rad, centre `nut`) and the gripper (grip point
  /// `grip`, fingers down at yaw `grip_yaw` rad, each finger opened `fingers` m and
  /// commanded to stay there); velocities zero. For tests and resets.
  void Place(const Eigen::Vector3d& nut, double nut_yaw, const Eigen::Vector3d& grip,
             double grip_yaw = 0.0, double fingers = kGripperFingerOpen);
  /// Moves the peg axis to (x, y) (m). For tests.
  void PlacePeg(const Eigen::Vector2d& xy);

 protected:
  void DoReset(std::mt19937_64& rng) override;
  void ApplyDrift(const std::string& target, double dx, double dy) override;
  Eigen::VectorXd ExtraState() const override;
  void SetExtraState(const Eigen::VectorXd& extra) override;
  void AddEnvKwargs(Json& kwargs) const override;

 private:
  void SyncPegMocap();

  int nut_qpos_ = 0;
  int nut_body_ = 0;
  int handle_site_ = 0;
  int peg_mocap_ = 0;
  int gripper_bodies_[3] = {0, 0, 0};  // base, left finger, right finger
  Eigen::Vector2d peg_{kSquarePegX, kSquarePegY};
  Eigen::Vector2d peg_drift_sign_{1.0, 1.0};
};

}  // namespace sgad
