#include "simulator/tasks/block_push/block_push_expert.h"

#include <algorithm>
#include <cmath>

namespace sgad {
namespace {

constexpr double kBlockRadius = 0.0283;  // circumscribed radius of a 4 cm square
constexpr double kStandOff = kBlockRadius + kBlockPushPusherRadius + 0.012;  // pre-push
constexpr double kContact = kBlockPushBlockHalfSize + kBlockPushPusherRadius;
constexpr double kDetourRadius = kBlockRadius + kBlockPushPusherRadius + 0.02;
constexpr double kDone = 0.012;          // a block this close to its target is finished
constexpr double kPushStep = 0.02;       // m per step while pushing
constexpr double kOffLine = 0.012;       // re-approach when this far off the push line

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Distance from `p` to the segment a-b.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

BlockPushExpert::BlockPushExpert(const BlockPush& task, const ExpertConfig& config)
    : TaskExpert(task, config) {
}

void BlockPushExpert::Reset(uint64_t seed) {
  rng_.seed(seed);
  const bool block_first = std::bernoulli_distribution(config_.mode_balance)(rng_);
  order_[0] = block_first ? 0 : 1;
  order_[1] = 1 - order_[0];
  mode_ = block_first ? "block_first" : "block2_first";
  current_ = 0;
  phase_ = Phase::kApproach;
  back_off_steps_ = 0;
}

Eigen::Vector2d BlockPushExpert::StepTowards(const Eigen::Vector2d& goal, bool avoid) const {
  const Eigen::Vector2d from = task_.EffectorTarget();
  Eigen::Vector2d waypoint = goal;
  if (avoid) {
    // Go around whichever block is in the way, on a circle about its centre.
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d c = task_.BlockPose(i).head<2>();
      if (SegmentDistance(c, from, goal) < kBlockRadius + kBlockPushPusherRadius + 0.004 &&
          (goal - c).norm() > kBlockRadius) {
        const Eigen::Vector2d r = from - c;
        const double side = Cross(r, goal - c) >= 0.0 ? 1.0 : -1.0;
        const double angle = std::atan2(r.y(), r.x()) + side * 0.6;
        waypoint = c + kDetourRadius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        break;
      }
    }
  }
  Eigen::Vector2d delta = waypoint - from;
  if (delta.norm() > kBlockPushMaxStep) delta *= kBlockPushMaxStep / delta.norm();
  return delta;
}

Eigen::VectorXd BlockPushExpert::Act() {
  // The task takes positions: every step below is planned as a move of the effector
  // target and commanded as the point it leads to.
  return task_.EffectorTarget() + Move();
}

Eigen::Vector2d BlockPushExpert::Move() {
  if (current_ >= 2) return Eigen::Vector2d::Zero();
  const int b = order_[current_];
  const Eigen::Vector2d block = task_.BlockPose(b).head<2>();
  const Eigen::Vector2d target = task_.TargetPosition(b);
  const Eigen::Vector2d to_target = target - block;
  const Eigen::Vector2d dir = to_target.norm() > 1e-9 ? Eigen::Vector2d(to_target.normalized())
                                                      : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d effector = task_.EffectorTarget();
  switch (phase_) {
    case Phase::kBackOff: {
      if (--back_off_steps_ <= 0) {
        phase_ = Phase::kApproach;
        ++current_;
      }
      const Eigen::Vector2d away = effector - block;
      return away.normalized() * kBlockPushMaxStep;
    }
    case Phase::kApproach: {
      if (to_target.norm() < kDone) {
        phase_ = Phase::kBackOff;
        back_off_steps_ = 2;
        return Eigen::Vector2d::Zero();
      }
      const Eigen::Vector2d pre = block - dir * kStandOff;
      if ((effector - pre).norm() < 0.004) {
        phase_ = Phase::kPush;
      } else {
        return StepTowards(pre, true);
      }
      [[fallthrough]];
    }
    case Phase::kPush: {
      if (to_target.norm() < kDone) {
        phase_ = Phase::kBackOff;
        back_off_steps_ = 2;
        return Eigen::Vector2d::Zero();
      }
      // Stay on the line through the block's centre towards the target.
      const Eigen::Vector2d behind = block - dir * kContact;
      const Eigen::Vector2d rel = effector - block;
      if (std::abs(Cross(dir, rel)) > kOffLine || rel.dot(dir) > 0.0 || rel.norm() > kStandOff + 0.02) {
        phase_ = Phase::kApproach;
        return StepTowards(block - dir * kStandOff, true);
      }
      const double advance = std::min(kPushStep, to_target.norm());
      return StepTowards(behind + dir * advance, false);
    }
  }
  return Eigen::Vector2d::Zero();
}

}  // namespace sgad
