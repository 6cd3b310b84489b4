#pragma once

// The Lift scripted expert: align above the cube, descend, close, lift.

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "simulator/expert.h"
#include "simulator/tasks/lift/lift.h"

namespace sgad {

/// Picks the cube up from privileged cube and gripper poses. Seeded multimodality: which
/// pair of cube faces it grasps (mode "faces_a" or "faces_b", 90 degrees apart in grasp
/// yaw; ExpertConfig::mode_balance is the probability of "faces_a"), and the approach:
/// the pre-grasp height and a lateral offset of the pre-grasp point, whose spread grows
/// with the variance level. Not thread-safe.
class LiftExpert : public TaskExpert<Lift> {
 public:
  /// Binds to `task` (must outlive the expert).
  LiftExpert(const Lift& task, const ExpertConfig& config);

  void Reset(uint64_t seed) override;
  /// The next action, in the task's control (TaskConfig::control).
  Eigen::VectorXd Act() override;
  bool UsesVariance() const override { return true; }

 private:
  /// The next action as a 7-D delta (planned in deltas whatever the control).
  Eigen::VectorXd DeltaAct();
  enum class Phase { kAbove, kDescend, kClose, kLift };

  /// Action moving the grip point towards `target` (at most `max_step` m) and the
  /// gripper towards yaw `yaw` with fingers down, with gripper command `grip`.
  Eigen::VectorXd MoveTo(const Eigen::Vector3d& target, double yaw, double grip,
                         double max_step) const;

  Phase phase_ = Phase::kAbove;
  double yaw_offset_ = 0.0;       // 0 or pi/2: which faces are grasped
  double pre_height_ = 0.08;      // pre-grasp height above the cube (m)
  Eigen::Vector2d pre_offset_{0.0, 0.0};  // lateral offset of the pre-grasp point (m)
  double grasp_yaw_ = 0.0;        // fixed once the descent starts
  int close_steps_ = 0;
  double lift_height_ = 0.0;
};

}  // namespace sgad
