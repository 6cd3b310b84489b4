#pragma once

// The Kitchen scripted expert: four sub-tasks per episode, in a seeded order, each by
// caging the object's fin, lever or handle between the fingers and moving it along its
// path.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "simulator/expert.h"
#include "simulator/tasks/kitchen/kitchen.h"

namespace sgad {

/// The sub-tasks the expert may do at variance level `level`, before it draws four of
/// them: "low": microwave, kettle, light switch, slide cabinet (the set of the original's
/// "complete" demonstrations); "medium": microwave and kettle plus two of the other five;
/// "high": any four of the seven. Throws std::invalid_argument naming the valid levels
/// for any other string. Thread-safe.
std::string KitchenVarianceDescription(const std::string& level);

/// Completes four sub-tasks from privileged object and gripper states. Seeded
/// multimodality: the set of sub-tasks (per the variance level, see
/// KitchenVarianceDescription) and their order (uniform over the permutations); the mode
/// is the order, e.g. "microwave>kettle>light_switch>slide_cabinet" (the sub-tasks
/// started so far). ExpertConfig::mode_balance is not used. Per sub-task: rise to a
/// travel height clear of every object (1.86 m), travel above the grasp point (for the
/// wall cabinets: in front of it, then climb and move in above the handle), turn the
/// fingers across the fin, lever or handle's path, descend, close, move it along its
/// path (arcs about a hinge, a line for the slide, the kettle towards its goal) until
/// its state is at the goal, open, lift (and back away from a cabinet door). A sub-task
/// whose work phase stalls is given up after a time limit. It tracks a drifting kettle
/// goal. Not thread-safe.
class KitchenExpert : public TaskExpert<Kitchen> {
 public:
  /// Binds to `task` (must outlive the expert). Throws std::invalid_argument for an
  /// unknown variance level, ConfigError for another bad config.
  KitchenExpert(const Kitchen& task, const ExpertConfig& config);

  void Reset(uint64_t seed) override;
  /// The next action, in the task's control (TaskConfig::control).
  Eigen::VectorXd Act() override;
  /// This episode's sub-tasks, in order.
  const std::vector<KitchenSubtask>& Plan() const { return plan_; }

 private:
  /// The next action as a 7-D delta (planned in deltas whatever the control).
  Eigen::VectorXd DeltaAct();
  enum class Phase { kRise, kTravel, kClimb, kEnter, kDescend, kClose, kWork, kOpen, kLift, kBack, kDone };

  /// Starts plan_[next_] (or finishes).
  void StartSubtask();
  /// Moves to `next` and resets the phase step counter.
  void Enter(Phase next);
  /// The gripper yaw (rad) that puts the fingers across the path of the current
  /// sub-task's grasp point, the equivalent modulo pi nearest to the current yaw.
  double GraspYaw() const;
  /// The next grip-point target of the work phase, and its yaw; false once the
  /// sub-task's state has reached its goal.
  bool WorkTarget(Eigen::Vector3d& target, double& yaw) const;
  /// Action moving the grip point towards `target` (at most `max_step` m) and turning the
  /// gripper towards yaw `yaw` with fingers down (at most 0.4 rad), with gripper command
  /// `grip`; `reached` tells whether the target and yaw are met within tolerance.
  Eigen::VectorXd MoveTo(const Eigen::Vector3d& target, double yaw, double grip, double max_step,
                         bool* reached = nullptr) const;
  /// Whether the current sub-task's object is a wall cabinet (approached from the front).
  bool HighObject() const;

  std::vector<KitchenSubtask> plan_;
  size_t next_ = 0;            // index in plan_ of the current sub-task
  Phase phase_ = Phase::kDone;
  int phase_steps_ = 0;        // control steps spent in the current phase
  double yaw_ = 0.0;           // grasp yaw of the current sub-task (rad)
  double work_z_ = 0.0;        // grip height while working (m)
  Eigen::Vector3d lift_target_{0.0, 0.0, 0.0};
};

}  // namespace sgad
