#pragma once

// The Square scripted expert: grasp a bar of the nut's ring, lift, carry it over the peg,
// lower it onto the peg's top and let it drop over the peg, open, retreat.

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "simulator/expert.h"
#include "simulator/tasks/square/square.h"

namespace sgad {

/// The dataset-variance parameters of paper Table 1 for one level, as this expert uses
/// them (each a half-width of a uniform draw made once per episode). Plain data.
struct SquareVariance {
  /// Dimensionless: lateral offset of the pre-grasp point (x 0.1 m) and sideways detour
  /// of the carry, as a fraction of the pick-to-peg distance (x 0.5).
  double offset_scale = 0.0;
  double grasp_position = 0.0;  ///< grasp point shift along the grasped bar (m)
  double pick_rotation = 0.0;   ///< grasp yaw offset (rad)
  double peg_lateral = 0.0;     ///< release point offset from the peg axis, in x and y (m)
  double peg_height = 0.0;      ///< extra carry height above the peg top, in [0, this] (m)
  double nut_height = 0.0;      ///< extra pre-grasp height above the nut, in [0, this] (m)
};

/// Table 1's values for `level` ("low": offset 0.08, 0.008 m/rad, heights 0.04 m;
/// "medium": 0.25, 0.008, 0.05; "high": 0.3, 0.009, 0.055). Throws std::invalid_argument
/// naming the valid levels for any other string. Thread-safe.
SquareVariance SquareVarianceLevel(const std::string& level);

/// Puts the nut on the peg from privileged nut, peg and gripper poses. It grasps one of
/// the two ring bars beside the handle bar (mode "left_bar": the bar on the nut's +y
/// side, or "right_bar"; ExpertConfig::mode_balance is the probability of "left_bar"),
/// across the bar and at the nut's centre of mass along it, so gravity cannot pivot the
/// nut about the finger axis and is held by the fingers' full height. Phases: approach
/// above the grasp point, descend, close, lift slowly, carry (through a seeded detour,
/// turning the nut square to the peg), lower until the nut's bottom is just above the
/// peg's top, open (the nut drops over the peg), retreat; if the nut slips out of the
/// fingers or misses the peg it grasps again. It tracks a drifting peg using the peg's
/// velocity over the last control step. ExpertConfig::variance selects the Table 1
/// level (SquareVarianceLevel). Not thread-safe.
class SquareExpert : public TaskExpert<Square> {
 public:
  /// Binds to `task` (must outlive the expert). Throws std::invalid_argument for an
  /// unknown variance level, ConfigError for another bad config.
  SquareExpert(const Square& task, const ExpertConfig& config);

  void Reset(uint64_t seed) override;
  /// The next action, in the task's control (TaskConfig::control).
  Eigen::VectorXd Act() override;
  bool UsesVariance() const override { return true; }

 private:
  /// The next action as a 7-D delta (planned in deltas whatever the control).
  Eigen::VectorXd DeltaAct();
  enum class Phase { kApproach, kDescend, kClose, kLift, kCarry, kLower, kRelease, kRetreat };

  /// The grasp point on the chosen bar (world, m) and the gripper yaw grasping it (rad,
  /// the equivalent modulo pi nearest to the current yaw).
  Eigen::Vector3d GraspPoint() const;
  double GraspYaw() const;
  /// Action moving the grip point towards `target`, which itself moves by `target_step`
  /// (m) during this control step, at most `max_step` m per step faster than the target
  /// (and changing the step by at most `max_accel` m per step), turning the gripper
  /// towards yaw `yaw` (fingers down) by at most `max_turn` rad, with gripper command `grip`.
  Eigen::VectorXd MoveTo(const Eigen::Vector3d& target, double yaw, double grip, double max_step,
                         double max_accel, double max_turn,
                         const Eigen::Vector3d& target_step = Eigen::Vector3d::Zero());
  /// Lowest point of the nut's ring (m).
  double NutBottom() const;
  /// True when the nut has moved away from where the fingers grasped it.
  bool NutSlipped() const;
  /// Starts over from the approach (fingers half open).
  void Regrasp();

  SquareVariance variance_;
  Phase phase_ = Phase::kApproach;
  double bar_side_ = 1.0;                  // +1: the nut's +y bar, -1: its -y bar
  double grasp_along_ = 0.0;               // grasp shift along the bar (m)
  double grasp_yaw_offset_ = 0.0;          // rad
  Eigen::Vector2d pre_offset_{0.0, 0.0};   // lateral offset of the pre-grasp point (m)
  double pre_height_ = 0.05;               // pre-grasp height above the grasp point (m)
  double carry_clearance_ = 0.02;          // nut bottom above the peg top while carrying (m)
  double detour_ = 0.0;                    // sideways detour, fraction of the carry distance
  Eigen::Vector2d place_offset_{0.0, 0.0}; // release point minus peg axis (m)
  Eigen::Vector3d last_step_{0.0, 0.0, 0.0};  // grip-point delta of the last action (m)
  Eigen::Vector2d last_peg_{0.0, 0.0};     // peg axis at the previous Act() (m)
  Eigen::Vector2d peg_velocity_{0.0, 0.0}; // peg displacement per control step (m)
  Eigen::Vector3d grasp_in_nut_{0.0, 0.0, 0.0};  // grip point in the nut frame once closed (m)
  Eigen::Vector2d via_{0.0, 0.0};          // carry via point of the nut centre (m)
  bool via_reached_ = false;
  int phase_steps_ = 0;                    // control steps spent in the current phase
};

}  // namespace sgad
