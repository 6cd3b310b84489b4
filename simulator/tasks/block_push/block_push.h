#pragma once

// BlockPush (Diffusion Policy's multimodal block pushing): push two blocks into two
// target zones, in either order.

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "simulator/task.h"

namespace sgad {

/// BlockPush constants (DESIGN §3), in m, s and rad.
inline constexpr double kBlockPushControlHz = 10.0;     ///< control rate
inline constexpr int kBlockPushHorizon = 350;           ///< control steps per episode
inline constexpr double kBlockPushTolerance = 0.05;     ///< a block is in a target within this distance
inline constexpr double kBlockPushMaxStep = 0.03;       ///< largest effector-target move per step and axis (m)
inline constexpr double kBlockPushBlockHalfSize = 0.02; ///< blocks are 4 cm squares
inline constexpr double kBlockPushPusherRadius = 0.0125;  ///< pusher disk radius
/// Effector-target workspace [x0, x1] x [y0, y1].
inline constexpr double kBlockPushWorkspaceX0 = 0.05, kBlockPushWorkspaceX1 = 0.65;
inline constexpr double kBlockPushWorkspaceY0 = -0.35, kBlockPushWorkspaceY1 = 0.35;

/// The BlockPush task. Action (2): the effector target's position (m; position control,
/// like Diffusion Policy's and BID's `blockpush_lowdim_seed_abs` runs), clipped to the
/// workspace; per control step the target moves towards it by at most 0.03 m on each
/// axis (our limit, the delta actions' range, so a far goal is not reached in one jump),
/// and the kinematic pusher reaches its target within the step. Observation
/// (16), IBC's keys: block_translation (2),
/// block_orientation (1), block2_translation (2), block2_orientation (1),
/// effector_translation (2), effector_target_translation (2), target_translation (2),
/// target_orientation (1), target2_translation (2), target2_orientation (1); a block's
/// orientation is its yaw modulo its quarter-turn symmetry, in [-pi/4, pi/4] rad. Reward:
/// 0.5 per block in a distinct target (so max reward >= 0.5 is p1, 1 is p2); success
/// (p2): both blocks in distinct targets. No drift targets. Not thread-safe.
class BlockPush : public Task {
 public:
  /// Builds the task from its embedded MJCF model. Throws on a bad config.
  explicit BlockPush(const TaskConfig& config = {});

  std::vector<ObsKey> ObservationKeys() const override;
  Eigen::VectorXd Observation() const override;
  Eigen::VectorXd ActionLow() const override;
  Eigen::VectorXd ActionHigh() const override;
  /// The effector target itself: it stays put.
  Eigen::VectorXd HoldAction() const override { return effector_target_; }
  double Reward() const override { return 0.5 * BlocksInTargets(); }
  bool Success() const override { return BlocksInTargets() == 2; }

  /// Number of blocks in distinct targets (0, 1 or 2): p1 is >= 1, p2 is 2.
  int BlocksInTargets() const;
  /// Block `i` (0: "block", 1: "block2") pose: x, y (m), yaw (rad).
  Eigen::Vector3d BlockPose(int i) const;
  /// Target `i` (0: "target", 1: "target2") centre (m).
  Eigen::Vector2d TargetPosition(int i) const { return targets_[i]; }
  /// Pusher position (m).
  Eigen::Vector2d EffectorPosition() const;
  /// The pusher's commanded position (m).
  Eigen::Vector2d EffectorTarget() const { return effector_target_; }
  /// Places blocks, pusher (and its target) and target zones; for tests.
  void Place(const Eigen::Vector3d& block, const Eigen::Vector3d& block2,
             const Eigen::Vector2d& effector, const Eigen::Vector2d& target,
             const Eigen::Vector2d& target2);

 protected:
  void DoReset(std::mt19937_64& rng) override;
  void DoControlStep(const Eigen::VectorXd& action) override;
  Eigen::VectorXd ExtraState() const override;
  void SetExtraState(const Eigen::VectorXd& extra) override;
  void AddEnvKwargs(Json& kwargs) const override;

 private:
  void SyncTargetMocaps();

  int block_qpos_[2] = {0, 0};
  int block_dof_[2] = {0, 0};
  int pusher_qpos_ = 0;
  int pusher_dof_ = 0;
  int target_mocap_[2] = {0, 0};
  Eigen::Vector2d targets_[2];
  double target_yaw_[2] = {0.0, 0.0};
  Eigen::Vector2d effector_target_ = Eigen::Vector2d::Zero();
};

}  // namespace sgad
