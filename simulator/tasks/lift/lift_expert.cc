#include "simulator/tasks/lift/lift_expert.h"

#include <algorithm>
#include <cmath>

namespace sgad {
namespace {

constexpr double kAlignTolerance = 0.004;  // m
constexpr double kYawTolerance = 0.03;     // rad
constexpr int kCloseSteps = 8;             // 0.4 s to close the fingers
constexpr double kApproachStep = 0.03;     // m per control step towards the pre-grasp point
constexpr double kDescentStep = 0.015;     // m per control step near the cube
constexpr double kLiftClearance = 0.12;    // lift the cube this far (m)

/// Yaw (rad) of the body x axis of `q` projected onto the horizontal plane.
double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

/// The angle equal to `a` modulo `period` nearest to `reference`.
double Nearest(double a, double period, double reference) {
  return reference + std::remainder(a - reference, period);
}

double VarianceScale(const std::string& level) {
  if (level == "high") return 3.0;
  if (level == "medium") return 2.0;
  return 1.0;
}

}  // namespace

LiftExpert::LiftExpert(const Lift& task, const ExpertConfig& config) : TaskExpert(task, config) {
}

void LiftExpert::Reset(uint64_t seed) {
  rng_.seed(seed);
  const bool faces_a = std::bernoulli_distribution(config_.mode_balance)(rng_);
  const double scale = VarianceScale(config_.variance);
  yaw_offset_ = faces_a ? 0.0 : M_PI / 2.0;
  pre_height_ = std::uniform_real_distribution<double>(0.05, 0.05 + 0.04 * scale)(rng_);
  std::uniform_real_distribution<double> lateral(-0.02 * scale, 0.02 * scale);
  pre_offset_ = Eigen::Vector2d(lateral(rng_), lateral(rng_));
  mode_ = faces_a ? "faces_a" : "faces_b";
  phase_ = Phase::kAbove;
  close_steps_ = 0;
}

Eigen::VectorXd LiftExpert::MoveTo(const Eigen::Vector3d& target, double yaw, double grip,
                                   double max_step) const {
  Eigen::Vector3d delta = target - task_.GripPosition();
  if (delta.norm() > max_step) delta *= max_step / delta.norm();
  const Eigen::AngleAxisd turn = TurnToYaw(task_.GripOrientation(), yaw);
  return GripperAction(delta, turn.axis() * turn.angle(), grip);
}

Eigen::VectorXd LiftExpert::Act() { return task_.CommandFromDelta(DeltaAct()); }

Eigen::VectorXd LiftExpert::DeltaAct() {
  const Eigen::Vector3d cube = task_.CubePosition();
  const Eigen::Vector3d grip = task_.GripPosition();
  const double current_yaw = Yaw(task_.GripOrientation());
  // The cube's faces repeat every 90 degrees, the gripper every 180.
  const double face_yaw = Yaw(task_.CubeOrientation()) + yaw_offset_;
  const double yaw = Nearest(face_yaw, M_PI, current_yaw);
  switch (phase_) {
    case Phase::kAbove: {
      const Eigen::Vector3d target =
          cube + Eigen::Vector3d(pre_offset_.x(), pre_offset_.y(), pre_height_);
      if ((grip - target).norm() < kAlignTolerance && std::abs(yaw - current_yaw) < kYawTolerance) {
        phase_ = Phase::kDescend;
        grasp_yaw_ = yaw;
      }
      return MoveTo(target, yaw, -1.0, kApproachStep);
    }
    case Phase::kDescend: {
      const Eigen::Vector3d target = cube;
      if ((grip - target).norm() < kAlignTolerance * 0.5) phase_ = Phase::kClose;
      return MoveTo(target, grasp_yaw_, -1.0, kDescentStep);
    }
    case Phase::kClose: {
      if (++close_steps_ >= kCloseSteps) {
        phase_ = Phase::kLift;
        lift_height_ = grip.z() + kLiftClearance;
      }
      return MoveTo(grip, grasp_yaw_, 1.0, 0.0);
    }
    case Phase::kLift:
      return MoveTo(Eigen::Vector3d(grip.x(), grip.y(), lift_height_), grasp_yaw_, 1.0, 0.02);
  }
  return task_.DeltaHoldAction();
}

}  // namespace sgad
