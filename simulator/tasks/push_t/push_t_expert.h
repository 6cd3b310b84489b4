#pragma once

// The PushT scripted expert: a closed-loop quasi-static pushing planner over the
// privileged block and goal poses.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "simulator/expert.h"
#include "simulator/tasks/push_t/push_t.h"

namespace sgad {

/// Pushes the T onto the goal. Every control step it scores contact points sampled on
/// the T's outline by how much of the pose error (COM position, and angle scaled by the
/// T's radius of gyration) one frictionless push there removes, pushes at the chosen
/// one, and switches (retreat, go around the block, approach along the normal) when
/// another contact is clearly better. Seeded multimodality: the side of the T (local
/// left/right of its axis) of the first contact, and the direction in which the agent
/// goes around the block, are drawn per episode. Under drift it plans an interception:
/// with goal drift it places the block on the goal's predicted pose at a future step and
/// waits there; with block drift it places the block upstream of the goal by a fixed
/// number of drift steps and lets the drift carry it through the goal. It re-plans every
/// step, and re-engages when the waiting block is disturbed or the interception missed.
/// Mode(): "left" or "right", the side of the first contact. Not thread-safe.
class PushTExpert : public TaskExpert<PushT> {
 public:
  /// Binds to `task` (must outlive the expert). ExpertConfig::mode_balance is the
  /// probability of the "left" mode.
  PushTExpert(const PushT& task, const ExpertConfig& config);

  void Reset(uint64_t seed) override;
  Eigen::VectorXd Act() override;

 private:
  /// A contact point on the T's outline, in the T's local frame.
  struct Contact {
    Eigen::Vector2d point;   ///< on the outline
    Eigen::Vector2d normal;  ///< outward unit normal
  };
  /// A contact's value for the current state.
  struct Evaluation {
    double score = 0.0;    ///< error removed per unit of twist (mm in the error metric)
    double advance = 0.0;  ///< agent advance into the block that removes it (mm)
  };
  enum class Phase { kApproach, kPush, kRetreat, kWait };

  Evaluation Evaluate(const Contact& c, const Pose2& block, const Pose2& goal) const;
  int ChooseContact(const Pose2& block, const Pose2& goal, bool first) const;
  Eigen::Vector2d ApproachTarget(const Eigen::Vector2d& agent, const Eigen::Vector2d& pre,
                                 const Pose2& block);
  bool SegmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Pose2& block,
                    double clearance) const;
  /// The pose the block should be pushed to now (the goal, or the interception pose).
  Pose2 PlanTarget();
  /// The block's drift per control step (zero unless the block drifts).
  Eigen::Vector2d BlockDrift() const;

  std::vector<Contact> contacts_;
  Eigen::Vector2d com_local_;
  double inertia_ = 0.0;       // about the COM (kg mm^2)
  double gyration_ = 0.0;      // sqrt(I/m) (mm)
  double detour_radius_ = 0.0; // circle around the COM that clears the T (mm)

  bool prefer_left_ = true;
  double detour_sign_ = 1.0;  // preferred direction of the first detour, +1 counter-clockwise
  double detour_ = 0.0;       // direction of the detour in progress; 0: none
  Phase phase_ = Phase::kApproach;
  int contact_ = -1;
  int retreat_steps_ = 0;
  bool pushed_ = false;
  int intercept_step_ = -1;  // goal drift: the step at which the goal reaches the block
  Pose2 settled_pose_;       // block pose when the expert stopped pushing to wait
  int settle_step_ = 0;
};

}  // namespace sgad
