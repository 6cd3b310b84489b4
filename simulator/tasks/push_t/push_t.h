#pragma once

// PushT (Diffusion Policy's pymunk environment) rebuilt in MuJoCo, in millimetres:
// push a T-shaped block onto a fixed (or drifting) goal pose with a disk agent.

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "simulator/polygon.h"
#include "simulator/task.h"

namespace sgad {

/// PushT constants (DESIGN §3), in mm, s and rad.
inline constexpr double kPushTWorkspace = 512.0;     ///< actions lie in [0, kPushTWorkspace]^2
inline constexpr double kPushTAgentRadius = 15.0;    ///< agent disk radius
inline constexpr double kPushTKp = 100.0;            ///< PD stiffness (1/s^2)
inline constexpr double kPushTKd = 20.0;             ///< PD damping (1/s)
inline constexpr double kPushTControlHz = 10.0;      ///< control rate
inline constexpr double kPushTSuccessCoverage = 0.95;  ///< success when coverage exceeds this
inline constexpr double kPushTGoalArea = 6300.0;     ///< area of the T
inline constexpr int kPushTHorizon = 300;            ///< control steps per episode
inline constexpr int kPushTDriftHorizon = 400;       ///< control steps per episode under drift
inline constexpr double kPushTGoalDriftMin = 156.0;  ///< drifting goal x/y stays in [min, max]
inline constexpr double kPushTGoalDriftMax = 356.0;  ///< (reflecting at the bounds)
/// The reference goal pose (256, 256, pi/4).
Pose2 PushTDefaultGoal();
/// The T in its local frame: bar [-60,60]x[0,30] and stem [-15,15]x[30,120].
std::vector<ConvexPolygon> PushTLocalShape();
/// The T's pieces at `pose`.
std::vector<ConvexPolygon> PushTShape(const Pose2& pose);
/// The 9 observed keypoints of the T in its local frame.
std::vector<Eigen::Vector2d> PushTLocalKeypoints();
/// Coverage area(block ∩ goal) / area(goal), by exact polygon clipping. Thread-safe.
double PushTCoverage(const Pose2& block, const Pose2& goal);

/// The PushT task. Observation: "keypoint" (9 block keypoints, x/y interleaved, 18),
/// "agent_pos" (2), and "goal_pose" (x, y, theta; 3) when the drift target is "goal".
/// Action: absolute agent target (x, y) in [0, 512]^2 mm. Drift targets: "block"
/// (the reference's dynamic PushT: the block is shifted each control step) and "goal"
/// (the goal pose moves, reflecting inside [156, 356] mm so it stays reachable).
/// State extras: goal pose (3) and the goal drift direction signs (2).
/// Not thread-safe (one instance per thread).
class PushT : public Task {
 public:
  /// Builds the task from its embedded MJCF model. Throws on a bad config.
  explicit PushT(const TaskConfig& config = {});

  std::vector<ObsKey> ObservationKeys() const override;
  Eigen::VectorXd Observation() const override;
  Eigen::VectorXd ActionLow() const override;
  Eigen::VectorXd ActionHigh() const override;
  /// The agent's current position: the PD law then brings it to rest.
  Eigen::VectorXd HoldAction() const override;
  /// clip(coverage / 0.95, 0, 1).
  double Reward() const override;
  /// coverage > 0.95.
  bool Success() const override;
  Eigen::Vector2d DriftTargetPosition(const std::string& target) const override;

  /// Block pose (mm, rad).
  Pose2 BlockPose() const;
  /// Goal pose (mm, rad).
  Pose2 GoalPose() const { return goal_; }
  /// Agent position (mm).
  Eigen::Vector2d AgentPosition() const;
  /// Agent velocity (mm/s).
  Eigen::Vector2d AgentVelocity() const;
  /// Current coverage of the goal by the block, in [0, 1].
  double Coverage() const { return PushTCoverage(BlockPose(), goal_); }
  /// Where the goal will be after `steps` more control steps, given the configured goal
  /// drift (privileged information for the expert; the goal itself for other drift).
  Pose2 PredictGoal(int steps) const;
  /// Places the block and agent (velocities zero) and the goal; for tests and tools.
  void Place(const Pose2& block, const Eigen::Vector2d& agent, const Pose2& goal);

 protected:
  int DefaultHorizon() const override;
  void DoReset(std::mt19937_64& rng) override;
  void DoControlStep(const Eigen::VectorXd& action) override;
  void ApplyDrift(const std::string& target, double dx, double dy) override;
  Eigen::VectorXd ExtraState() const override;
  void SetExtraState(const Eigen::VectorXd& extra) override;
  void AddEnvKwargs(Json& kwargs) const override;

 private:
  void SyncGoalMocap();
  /// Moves `goal` one control step of the configured goal drift, reflecting at the bounds.
  void AdvanceGoal(Pose2& goal, Eigen::Vector2d& sign) const;

  int block_qpos_ = 0;  // address of block_x; block_y, block_theta follow
  int block_dof_ = 0;
  int agent_qpos_ = 0;  // address of agent_x; agent_y follows
  int agent_dof_ = 0;
  int goal_mocap_ = 0;
  Pose2 goal_;
  Eigen::Vector2d goal_drift_sign_{1.0, 1.0};
};

}  // namespace sgad
