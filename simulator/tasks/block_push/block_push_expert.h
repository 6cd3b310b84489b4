#pragma once

// The BlockPush scripted expert: push one block, then the other, into the targets.

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "simulator/expert.h"
#include "simulator/tasks/block_push/block_push.h"

namespace sgad {

/// Pushes each block through its centre towards its target from privileged poses:
/// approach a point behind the block (going around it when the way is blocked), push
/// along the line to the target while re-aiming every step, back off, next block.
/// Seeded multimodality: which block goes first (Mode(): "block_first" or
/// "block2_first"; ExpertConfig::mode_balance is the probability of the first). Each
/// block goes to the target on its side ("block" to "target"); the task counts either
/// assignment. Commands positions (the task's control): the effector target plus the
/// planned move. Not thread-safe.
class BlockPushExpert : public TaskExpert<BlockPush> {
 public:
  /// Binds to `task` (must outlive the expert).
  BlockPushExpert(const BlockPush& task, const ExpertConfig& config);

  void Reset(uint64_t seed) override;
  Eigen::VectorXd Act() override;

 private:
  enum class Phase { kApproach, kPush, kBackOff };

  /// This step's move of the effector target (m), advancing the phase.
  Eigen::Vector2d Move();

  /// A step of at most kMaxStep from the effector target towards `goal`, around block
  /// `block` on a circle when the straight way would hit it.
  Eigen::Vector2d StepTowards(const Eigen::Vector2d& goal, bool avoid) const;

  int order_[2] = {0, 1};   // blocks in pushing order
  int current_ = 0;         // index into order_
  Phase phase_ = Phase::kApproach;
  int back_off_steps_ = 0;
};

}  // namespace sgad
