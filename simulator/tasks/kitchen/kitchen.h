#pragma once

// Kitchen (the Franka Kitchen multitask benchmark scene) with a floating
// parallel gripper instead of a Franka arm, in metres: seven articulated objects, and
// sub-tasks done in any order.

#include <array>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/floating_gripper.h"
#include "simulator/task.h"

namespace sgad {

/// The seven sub-tasks, in the order of the original's observation elements. Each names
/// the object it moves (and that object's joint in kitchen.xml).
enum class KitchenSubtask {
  kBottomBurner = 0,  ///< turn the bottom burner's knob
  kTopBurner,         ///< turn the top burner's knob
  kLightSwitch,       ///< flip the light switch
  kSlideCabinet,      ///< slide the slide cabinet's door open
  kHingeCabinet,      ///< swing the hinge cabinet's (right) door open
  kMicrowave,         ///< swing the microwave's door open
  kKettle,            ///< move the kettle from the bottom-left to the top-left burner
};

/// Kitchen constants, in m, s and rad.
inline constexpr int kKitchenSubtaskCount = 7;        ///< sub-tasks (objects)
inline constexpr int kKitchenJointCount = 6;          ///< articulated objects (all but the kettle)
inline constexpr int kKitchenTasksForSuccess = 4;     ///< sub-tasks an episode must complete
inline constexpr double kKitchenControlHz = 12.5;     ///< the original's rate (40 frames of 2 ms)
inline constexpr int kKitchenHorizon = 280;           ///< control steps per episode, as the original
inline constexpr double kKitchenBonusThresh = 0.3;    ///< the original's BONUS_THRESH
inline constexpr double kKitchenCounterTop = 1.56;    ///< counter surface height
inline constexpr double kKitchenMinGripHeight = 1.578;  ///< lowest grip point (fingertips clear the counter)
/// Kettle goal drift keeps the goal inside [low, high] in x and y (reflecting at the
/// bounds): on the counter, clear of the microwave, and more than the threshold away
/// from where the kettle starts.
inline constexpr double kKitchenGoalDriftLowX = -0.36;
inline constexpr double kKitchenGoalDriftHighX = -0.10;  ///< see kKitchenGoalDriftLowX
inline constexpr double kKitchenGoalDriftLowY = 0.70;    ///< see kKitchenGoalDriftLowX
inline constexpr double kKitchenGoalDriftHighY = 0.90;   ///< see kKitchenGoalDriftLowX

/// Registry-style name of sub-task `i` in [0, 7): "bottom_burner", "top_burner",
/// "light_switch", "slide_cabinet", "hinge_cabinet", "microwave", "kettle". Throws
/// std::invalid_argument otherwise. Thread-safe.
std::string KitchenSubtaskName(int i);
/// The sub-task named `name` (as KitchenSubtaskName); throws std::invalid_argument
/// listing the valid names otherwise. Thread-safe.
KitchenSubtask KitchenSubtaskFromName(const std::string& name);

/// The Kitchen task.
///
/// Scene: the original's seven objects with its joint ranges (kitchen.xml): burner knobs
/// (hinges, [-1.57, 0] rad), light switch (hinge, [-0.7, 0] rad), slide cabinet (slide,
/// [0, 0.44] m), hinge cabinet right door (hinge, [0, 1.57] rad), microwave door (hinge,
/// [-2.094, 0] rad) and the kettle (free body). Geometry is boxes; every object moves
/// only through the gripper's contacts.
///
/// Sub-task success, as the original's kitchen_multitask: an object's state within
/// kKitchenBonusThresh (Euclidean) of its goal, OBS_ELEMENT_GOALS: bottom burner -0.88,
/// top burner -0.92, light switch -0.69, slide cabinet 0.37, hinge cabinet 1.45,
/// microwave -0.75 (joint values, rad or m), kettle (-0.23, 0.75, 1.62, 0.99, 0, 0,
/// -0.06) (position and w x y z quaternion, in the original's world frame, which this
/// scene keeps for the kettle). Mapping to the original's elements: the burner elements'
/// second entries (a flame slide within 0.01 m of its goal) and the light switch's (a
/// 0.05 m slide coupled to the switch) are not modelled, and neither is the hinge
/// cabinet's left door (goal 0, never moved by the sub-task); the threshold is applied
/// unscaled to the remaining entries, which have the original's units and ranges. So a
/// knob counts between goal - 0.3 and goal + 0.3 rad (turned too far fails), the slide
/// cabinet from 0.07 m open, the hinge door from 1.15 rad, the microwave between -1.05
/// and -0.45 rad, the light switch below -0.39 rad. Once a sub-task's state passes, it
/// stays completed for the episode (the original removes completed tasks); the test runs
/// after each control step's physics, before the drift moves the kettle goal.
///
/// Metric: p_k = share of episodes completing at least k sub-tasks (k = 1..4). Reward and
/// score: sub-tasks completed / 4, capped at 1 (so the max reward is the score); success
/// and the episode's end: 4 completed. Horizon 280 control steps at 12.5 Hz (22.4 s), as
/// the original; physics 200 Hz, 16 steps per control step (the original runs 500 Hz, 40
/// steps; a 5 ms step keeps these box contacts stable at over 2,000 control steps/s).
///
/// Action under the default delta control (7, in [-1, 1]; GripperTask for "position"): the Lift action, i.e. grip-point delta position (x 0.05 m),
/// world-frame axis-angle delta (x 0.5 rad), gripper (-1 open, +1 close); the floating
/// gripper is kinematic. Observation (22, or 25 with kettle goal drift):
/// "robot0_eef_pos" (3), "robot0_eef_quat" (4, x y z w), "robot0_gripper_qpos" (2),
/// "object_qpos" (6: the joint states of bottom burner, top burner, light switch, slide
/// cabinet, hinge cabinet, microwave), "kettle_pose" (7: position, quaternion x y z w),
/// and "kettle_goal" (3: goal position) when the drift target is "kettle_goal".
///
/// Drift target "kettle_goal": the kettle's goal position moves by the configured
/// velocity (m per control step) in x and y, reflecting inside the kKitchenGoalDrift*
/// bounds; the kettle sub-task compares with the moved goal. State extras: completed
/// flags (7), kettle goal x, y and the drift direction signs (4). Not thread-safe.
class Kitchen : public GripperTask {
 public:
  /// Builds the task from its embedded MJCF model. Throws on a bad config.
  explicit Kitchen(const TaskConfig& config = {});

  std::vector<ObsKey> ObservationKeys() const override;
  Eigen::VectorXd Observation() const override;
  /// CompletedCount() / 4, capped at 1.
  double Reward() const override;
  /// At least 4 sub-tasks completed.
  bool Success() const override { return CompletedCount() >= kKitchenTasksForSuccess; }
  int NumStages() const override { return kKitchenTasksForSuccess; }
  int StagesCompleted() const override { return CompletedCount(); }
  /// (x, y) of the kettle goal (m) for target "kettle_goal"; throws std::invalid_argument
  /// otherwise.
  Eigen::Vector2d DriftTargetPosition(const std::string& target) const override;

  /// Sub-task `s`'s state: the joint value (1) or, for the kettle, position and w x y z
  /// quaternion (7).
  Eigen::VectorXd SubtaskState(KitchenSubtask s) const;
  /// Sub-task `s`'s goal, in the units of SubtaskState (the kettle's follows its drift).
  Eigen::VectorXd SubtaskGoal(KitchenSubtask s) const;
  /// Euclidean distance of SubtaskState(s) from SubtaskGoal(s).
  double SubtaskDistance(KitchenSubtask s) const;
  /// Whether the current state passes sub-task `s`'s test (distance < 0.3).
  bool SubtaskSatisfied(KitchenSubtask s) const { return SubtaskDistance(s) < kKitchenBonusThresh; }
  /// Whether sub-task `s` has been completed in this episode (latched).
  bool Completed(KitchenSubtask s) const { return completed_[static_cast<int>(s)]; }
  /// Number of sub-tasks completed in this episode.
  int CompletedCount() const;

  /// Joint value of articulated object `s` (rad or m); throws std::invalid_argument for
  /// the kettle.
  double JointValue(KitchenSubtask s) const;
  /// World position of the point the gripper holds to work object `s`: the middle of a
  /// knob's fin, the lever's tip, a handle bar at grip height, the kettle's handle (m).
  Eigen::Vector3d GraspPoint(KitchenSubtask s) const;
  /// World position of the origin of object `s`'s moving body; for hinges, a point on
  /// the (vertical) hinge axis (m).
  Eigen::Vector3d ObjectOrigin(KitchenSubtask s) const;
  /// World direction (unit) in which object `s`'s handle, fin or lever stands off its
  /// body: the outward normal of a door, the radial direction of a knob's fin (for the
  /// kettle, its local -y axis).
  Eigen::Vector3d HandleOutward(KitchenSubtask s) const;
  /// Kettle centre (m).
  Eigen::Vector3d KettlePosition() const;
  /// Kettle orientation.
  Eigen::Quaterniond KettleOrientation() const;
  /// Kettle goal position (m; z is the goal's 1.62).
  Eigen::Vector3d KettleGoal() const;

  /// Sets articulated object `s`'s joint value (clamped to its range), velocity zero.
  /// For tests and resets; completion flags are not touched.
  void SetJointValue(KitchenSubtask s, double value);
  /// Places the kettle upright at centre `position` with yaw `yaw` (rad), at rest.
  void PlaceKettle(const Eigen::Vector3d& position, double yaw);
  /// Places the gripper (grip point `grip`, fingers down at yaw `yaw` rad, fingers open),
  /// at rest.
  void PlaceGripper(const Eigen::Vector3d& grip, double yaw = 0.0);
  /// Moves the kettle goal to (x, y) (m). For tests.
  void PlaceKettleGoal(const Eigen::Vector2d& xy);

 protected:
  void DoReset(std::mt19937_64& rng) override;
  /// The gripper's control step, then latches the sub-tasks it completed.
  void DoControlStep(const Eigen::VectorXd& action) override;
  void ApplyDrift(const std::string& target, double dx, double dy) override;
  Eigen::VectorXd ExtraState() const override;
  void SetExtraState(const Eigen::VectorXd& extra) override;
  void AddEnvKwargs(Json& kwargs) const override;

 private:
  void SyncGoalMocap();
  /// Latches every sub-task whose state passes its test now.
  void UpdateCompleted();

  std::array<int, kKitchenJointCount> joint_qpos_{};
  std::array<int, kKitchenJointCount> joint_dof_{};
  std::array<int, kKitchenJointCount> joint_id_{};
  std::array<int, kKitchenSubtaskCount> body_{};
  std::array<int, kKitchenSubtaskCount> grasp_site_{};
  int kettle_qpos_ = 0;
  int kettle_dof_ = 0;
  int goal_mocap_ = 0;
  std::array<bool, kKitchenSubtaskCount> completed_{};
  Eigen::Vector2d kettle_goal_{-0.23, 0.75};
  Eigen::Vector2d goal_drift_sign_{1.0, 1.0};
};

}  // namespace sgad
