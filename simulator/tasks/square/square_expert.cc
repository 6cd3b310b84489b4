#include "simulator/tasks/square/square_expert.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {
namespace {

constexpr double kAlignTolerance = 0.004;   // m
constexpr double kYawTolerance = 0.03;      // rad
constexpr double kGraspHeight = 0.008;      // grip point above the bar's centre line (m)
constexpr double kFingerHalfWidth = 0.012;  // finger pad half-extent along the bar (m)
constexpr double kCrossBarClearance = 0.002;  // inner finger to the cross bars (m)
constexpr int kCloseSteps = 8;              // 0.4 s to close the fingers
constexpr int kReleaseSteps = 6;            // 0.3 s to open them
constexpr double kHalfOpen = 0.0;           // gripper command: fingers half open (22.5 mm each)
constexpr double kClose = 1.0;
constexpr double kApproachStep = 0.03;      // m per control step, empty gripper
constexpr double kDescentStep = 0.012;      // m per control step near the nut
constexpr double kCarryStep = 0.012;        // m per control step with the nut
constexpr double kLowerStep = 0.006;        // m per control step onto the peg
constexpr double kCarryAccel = 0.0015;      // change of the step per control step (m)
constexpr double kFreeAccel = 1.0;          // no acceleration limit
constexpr double kCarryTurn = 0.06;         // rad per control step with the nut
constexpr double kFreeTurn = 0.5;           // rad per control step, empty gripper
constexpr double kReleaseGap = 0.005;       // nut bottom above the peg top at release (m)
// How close the nut must be to its place point (m) and square to the peg (rad) before it
// is lowered, and (position) before it is released: loose enough for a learned policy to
// tell from the observation when the expert lowers (2 mm and 0.02 rad before). The place
// point is itself up to the level's peg_lateral (8 to 9 mm per axis) off the peg axis,
// against 12.5 mm between the peg and the hole's side, so a corner case can miss; the
// nut is then grasped again (no demonstration of 300 at any level, seed 1, released twice).
constexpr double kPlaceTolerance = 0.005;
constexpr double kPlaceYawTolerance = 0.05;
constexpr double kSlipTolerance = 0.012;    // grasp point drift that counts as a slip (m)
constexpr double kRetreatHeight = 0.13;     // grip point above the peg top after release (m)
constexpr int kRetreatCheckSteps = 12;      // control steps before checking the nut landed

/// Yaw (rad) of the body x axis of `q` projected onto the horizontal plane.
double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

/// The angle equal to `a` modulo `period` nearest to `reference`.
double Nearest(double a, double period, double reference) {
  return reference + std::remainder(a - reference, period);
}

/// `v` scaled down to norm at most `limit`.
template <typename V>
V Clamp(const V& v, double limit) {
  const double n = v.norm();
  return n > limit ? V(v * (limit / n)) : v;
}

}  // namespace

SquareVariance SquareVarianceLevel(const std::string& level) {
  if (level == "low") return {0.08, 0.008, 0.008, 0.008, 0.04, 0.04};
  if (level == "medium") return {0.25, 0.008, 0.008, 0.008, 0.05, 0.05};
  if (level == "high") return {0.3, 0.009, 0.009, 0.009, 0.055, 0.055};
  throw std::invalid_argument("square expert: unknown variance level '" + level +
                              "'; valid levels: low, medium, high");
}

namespace {
/// `config`, once its variance level is one SquareVarianceLevel knows: its message, which
/// lists the levels, comes before the generic validation's.
const ExpertConfig& WithKnownVariance(const ExpertConfig& config) {
  SquareVarianceLevel(config.variance);
  return config;
}
}  // namespace

SquareExpert::SquareExpert(const Square& task, const ExpertConfig& config)
    : TaskExpert(task, WithKnownVariance(config)), variance_(SquareVarianceLevel(config.variance)) {}

void SquareExpert::Reset(uint64_t seed) {
  rng_.seed(seed);
  const bool left = std::bernoulli_distribution(config_.mode_balance)(rng_);
  auto uniform = [this](double half) {
    return std::uniform_real_distribution<double>(-half, half)(rng_);
  };
  bar_side_ = left ? 1.0 : -1.0;
  mode_ = left ? "left_bar" : "right_bar";
  // Grasp at the centre of mass along the bar, shifted, but keep the inner finger off the
  // cross bars.
  const double reach = kSquareNutHoleHalf - kFingerHalfWidth - kCrossBarClearance;
  grasp_along_ = std::clamp(task_.NutCenterOfMass().x() + uniform(variance_.grasp_position), -reach, reach);
  grasp_yaw_offset_ = uniform(variance_.pick_rotation);
  pre_offset_ = Eigen::Vector2d(uniform(0.1 * variance_.offset_scale), uniform(0.1 * variance_.offset_scale));
  pre_height_ = 0.03 + std::uniform_real_distribution<double>(0.0, variance_.nut_height)(rng_);
  carry_clearance_ = 0.02 + std::uniform_real_distribution<double>(0.0, variance_.peg_height)(rng_);
  detour_ = uniform(0.5 * variance_.offset_scale);
  place_offset_ = Eigen::Vector2d(uniform(variance_.peg_lateral), uniform(variance_.peg_lateral));
  last_peg_ = task_.DriftTargetPosition("peg");
  peg_velocity_.setZero();
  Regrasp();
}

void SquareExpert::Regrasp() {
  phase_ = Phase::kApproach;
  phase_steps_ = 0;
  last_step_.setZero();
  via_reached_ = false;
}

Eigen::Vector3d SquareExpert::GraspPoint() const {
  const Eigen::Vector3d local(grasp_along_, bar_side_ * kSquareNutBarOffset, kGraspHeight);
  return task_.NutPosition() + task_.NutOrientation() * local;
}

double SquareExpert::GraspYaw() const {
  // Fingers close along the gripper's y axis, across the bar (the nut's y axis).
  return Nearest(Yaw(task_.NutOrientation()) + grasp_yaw_offset_, M_PI, Yaw(task_.GripOrientation()));
}

double SquareExpert::NutBottom() const {
  double bottom = 1e9;
  const Eigen::Quaterniond q = task_.NutOrientation();
  for (const double x : {-1.0, 1.0}) {
    for (const double y : {-1.0, 1.0}) {
      const Eigen::Vector3d corner(x * kSquareNutOuterHalf, y * kSquareNutOuterHalf, -kSquareNutHalfHeight);
      bottom = std::min(bottom, (task_.NutPosition() + q * corner).z());
    }
  }
  return bottom;
}

bool SquareExpert::NutSlipped() const {
  const Eigen::Vector3d grip_in_nut =
      task_.NutOrientation().conjugate() * (task_.GripPosition() - task_.NutPosition());
  return (grip_in_nut - grasp_in_nut_).norm() > kSlipTolerance;
}

Eigen::VectorXd SquareExpert::MoveTo(const Eigen::Vector3d& target, double yaw, double grip,
                                     double max_step, double max_accel, double max_turn,
                                     const Eigen::Vector3d& target_step) {
  const Eigen::Vector3d error = target - task_.GripPosition();
  // Trapezoidal speed profile relative to the moving target: never faster than the step
  // that still allows braking.
  const double distance = error.norm();
  const double speed = std::min({max_step, std::sqrt(2.0 * max_accel * distance), distance});
  const Eigen::Vector3d wanted =
      target_step + (distance > 0.0 ? Eigen::Vector3d(error * (speed / distance)) : Eigen::Vector3d::Zero());
  last_step_ += Clamp<Eigen::Vector3d>(wanted - last_step_, max_accel);
  const Eigen::AngleAxisd turn = TurnToYaw(task_.GripOrientation(), yaw);
  return GripperAction(last_step_, turn.axis() * std::min(turn.angle(), max_turn), grip);
}

Eigen::VectorXd SquareExpert::Act() { return task_.CommandFromDelta(DeltaAct()); }

Eigen::VectorXd SquareExpert::DeltaAct() {
  const Eigen::Vector2d peg = task_.DriftTargetPosition("peg");
  peg_velocity_ = peg - last_peg_;
  last_peg_ = peg;
  ++phase_steps_;
  const Eigen::Vector3d grip = task_.GripPosition();
  const Eigen::Vector3d nut = task_.NutPosition();
  const double grip_yaw = Yaw(task_.GripOrientation());
  const double peg_top = kSquareTableTop + kSquarePegTop;
  const auto enter = [this](Phase p) {
    phase_ = p;
    phase_steps_ = 0;
  };
  switch (phase_) {
    case Phase::kApproach: {
      const double yaw = GraspYaw();
      const Eigen::Vector3d target =
          GraspPoint() + Eigen::Vector3d(pre_offset_.x(), pre_offset_.y(), pre_height_);
      if ((grip - target).norm() < kAlignTolerance && std::abs(yaw - grip_yaw) < kYawTolerance &&
          task_.FingerOpenings().minCoeff() < 0.5 * kGripperFingerOpen + 0.002) {
        enter(Phase::kDescend);
      }
      return MoveTo(target, yaw, kHalfOpen, kApproachStep, kFreeAccel, kFreeTurn);
    }
    case Phase::kDescend: {
      const Eigen::Vector3d target = GraspPoint().cwiseMax(Eigen::Vector3d(-1.0, -1.0, kSquareMinGripHeight));
      if ((grip - target).norm() < 0.0015) enter(Phase::kClose);
      return MoveTo(target, GraspYaw(), kHalfOpen, kDescentStep, kFreeAccel, kFreeTurn);
    }
    case Phase::kClose: {
      if (phase_steps_ >= kCloseSteps) {
        grasp_in_nut_ = task_.NutOrientation().conjugate() * (grip - nut);
        last_step_.setZero();
        enter(Phase::kLift);
      }
      return MoveTo(grip, grip_yaw, kClose, 0.0, kFreeAccel, 0.0);
    }
    case Phase::kLift: {
      if (NutSlipped()) {
        Regrasp();
        return MoveTo(grip, grip_yaw, kHalfOpen, 0.0, kFreeAccel, 0.0);
      }
      const double lift = peg_top + carry_clearance_ - NutBottom();
      if (lift < 0.004) {
        const Eigen::Vector2d from = nut.head<2>(), to = peg + place_offset_;
        const Eigen::Vector2d along = to - from;
        via_ = 0.5 * (from + to) + detour_ * Eigen::Vector2d(-along.y(), along.x());
        via_reached_ = false;
        enter(Phase::kCarry);
      }
      return MoveTo(grip + Eigen::Vector3d(0.0, 0.0, lift), grip_yaw, kClose, kCarryStep, kCarryAccel, 0.0);
    }
    case Phase::kCarry:
    case Phase::kLower: {
      if (NutSlipped()) {
        Regrasp();
        return MoveTo(grip, grip_yaw, kHalfOpen, 0.0, kFreeAccel, 0.0);
      }
      // Turn the nut square to the peg (its sides repeat every 90 degrees): the gripper
      // turns by the same angle about the grip point.
      const double nut_yaw = Yaw(task_.NutOrientation());
      const double yaw_error = Nearest(0.0, M_PI / 2.0, nut_yaw) - nut_yaw;
      const double turn = std::clamp(yaw_error, -kCarryTurn, kCarryTurn);
      const Eigen::Vector3d offset = grip - nut;
      const Eigen::Vector3d offset_after = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * offset;
      const Eigen::Vector2d place = peg + place_offset_;
      Eigen::Vector2d nut_target = place;
      // Follow a drifting peg: the target moves with it during this step.
      Eigen::Vector3d target_step(peg_velocity_.x(), peg_velocity_.y(), 0.0);
      if (phase_ == Phase::kCarry && !via_reached_) {
        nut_target = via_;
        target_step.setZero();
        if ((nut.head<2>() - via_).norm() < 0.02) via_reached_ = true;
      }
      double nut_z = nut.z() + (peg_top + carry_clearance_ - NutBottom());
      if (phase_ == Phase::kCarry) {
        if (via_reached_ && (nut.head<2>() - place).norm() < kPlaceTolerance &&
            std::abs(yaw_error) < kPlaceYawTolerance) {
          enter(Phase::kLower);
        }
      } else {
        const double drop = NutBottom() - (peg_top + kReleaseGap);
        nut_z = nut.z() - drop;
        if (std::abs(drop) < 0.0015 && (nut.head<2>() - place).norm() < kPlaceTolerance) enter(Phase::kRelease);
      }
      const Eigen::Vector3d target = Eigen::Vector3d(nut_target.x(), nut_target.y(), nut_z) + offset_after;
      const double step = phase_ == Phase::kLower ? kLowerStep : kCarryStep;
      return MoveTo(target, grip_yaw + turn, kClose, step, kCarryAccel, kCarryTurn, target_step);
    }
    case Phase::kRelease: {
      if (phase_steps_ >= kReleaseSteps && task_.NutReleased()) enter(Phase::kRetreat);
      const Eigen::Vector3d target_step(peg_velocity_.x(), peg_velocity_.y(), 0.0);
      return MoveTo(grip, grip_yaw, kHalfOpen, kCarryStep, kFreeAccel, 0.0, target_step);
    }
    case Phase::kRetreat: {
      if (phase_steps_ >= kRetreatCheckSteps && !task_.NutOnPeg()) {
        Regrasp();
      }
      const Eigen::Vector3d target(grip.x(), grip.y(), peg_top + kRetreatHeight);
      return MoveTo(target, grip_yaw, kHalfOpen, kApproachStep, kFreeAccel, 0.0);
    }
  }
  return task_.DeltaHoldAction();
}

}  // namespace sgad
