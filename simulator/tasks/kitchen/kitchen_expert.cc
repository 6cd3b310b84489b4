#include "simulator/tasks/kitchen/kitchen_expert.h"

#include <algorithm>
#include <cmath>

#include "common/check/check.h"

namespace sgad {
namespace {

constexpr double kTravelHeight = 1.86;     // grip height clear of every counter object (m)
constexpr double kCabinetStandoff = 0.15;  // staging distance in front of a cabinet handle (m)
constexpr double kAbove = 0.06;            // height above a cabinet handle before descending (m)
constexpr double kTravelStep = 0.045;      // m per control step between objects
constexpr double kDescentStep = 0.03;      // m per control step near an object
constexpr double kWorkStep = 0.025;        // m per control step of a handle along its path
constexpr double kKettleStep = 0.02;       // m per control step of the kettle
constexpr double kMaxKnobTurn = 0.15;      // rad per control step of any hinge
constexpr double kMaxTurn = 0.4;           // rad per control step of the gripper
constexpr double kPositionTolerance = 0.003;  // m
constexpr double kYawTolerance = 0.03;        // rad
constexpr double kJointTolerance = 0.03;      // rad or m: a joint at its goal
constexpr double kKettleTolerance = 0.012;    // m: the kettle at its goal
constexpr int kGripSteps = 3;                 // control steps to close or open the fingers
constexpr int kMaxWorkSteps = 60;             // a stalled sub-task is given up after this

double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

/// The angle equal to `a` modulo `period` nearest to `reference`.
double Nearest(double a, double period, double reference) {
  return reference + std::remainder(a - reference, period);
}

bool IsHinge(KitchenSubtask s) { return s != KitchenSubtask::kSlideCabinet && s != KitchenSubtask::kKettle; }

std::vector<KitchenSubtask> Candidates(const std::string& level) {
  using S = KitchenSubtask;
  if (level == "low") return {S::kMicrowave, S::kKettle, S::kLightSwitch, S::kSlideCabinet};
  if (level == "medium" || level == "high") {
    return {S::kBottomBurner, S::kTopBurner, S::kLightSwitch, S::kSlideCabinet,
            S::kHingeCabinet, S::kMicrowave, S::kKettle};
  }
  SGAD_THROW("kitchen expert: unknown variance level '" + level +
                               "'; valid levels: low, medium, high");
  return {};
}

}  // namespace

std::string KitchenVarianceDescription(const std::string& level) {
  Candidates(level);  // validates
  if (level == "low") return "microwave, kettle, light_switch, slide_cabinet";
  if (level == "medium") return "microwave, kettle and two of the other five";
  return "any four of the seven";
}

KitchenExpert::KitchenExpert(const Kitchen& task, const ExpertConfig& config)
    : TaskExpert(task, config) {
  Candidates(config_.variance);
}

void KitchenExpert::Reset(uint64_t seed) {
  rng_.seed(seed);
  using S = KitchenSubtask;
  std::vector<S> pool = Candidates(config_.variance);
  plan_.clear();
  if (config_.variance == "medium") {
    plan_ = {S::kMicrowave, S::kKettle};
    pool = {S::kBottomBurner, S::kTopBurner, S::kLightSwitch, S::kSlideCabinet, S::kHingeCabinet};
  }
  // Draw the rest of the set without replacement, then shuffle the whole plan.
  while (static_cast<int>(plan_.size()) < kKitchenTasksForSuccess) {
    const size_t k = std::uniform_int_distribution<size_t>(0, pool.size() - 1)(rng_);
    plan_.push_back(pool[k]);
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(k));
  }
  for (size_t i = plan_.size() - 1; i > 0; --i) {
    std::swap(plan_[i], plan_[std::uniform_int_distribution<size_t>(0, i)(rng_)]);
  }
  next_ = 0;
  mode_.clear();
  StartSubtask();
}

void KitchenExpert::StartSubtask() {
  if (next_ >= plan_.size()) {
    Enter(Phase::kDone);
    return;
  }
  mode_ += (next_ ? ">" : "") + KitchenSubtaskName(static_cast<int>(plan_[next_]));
  Enter(Phase::kRise);
}

void KitchenExpert::Enter(Phase next) {
  phase_ = next;
  phase_steps_ = 0;
}

bool KitchenExpert::HighObject() const {
  const KitchenSubtask s = plan_[next_];
  return s == KitchenSubtask::kSlideCabinet || s == KitchenSubtask::kHingeCabinet;
}

double KitchenExpert::GraspYaw() const {
  const KitchenSubtask s = plan_[next_];
  const double current = Yaw(task_.GripOrientation());
  double yaw = 0.0;
  if (IsHinge(s)) {
    // Fingers across the arc: the gripper's x axis along the radius.
    const Eigen::Vector3d radial = task_.GraspPoint(s) - task_.ObjectOrigin(s);
    yaw = std::atan2(radial.y(), radial.x());
  } else if (s == KitchenSubtask::kSlideCabinet) {
    yaw = M_PI / 2.0;  // fingers along x, the slide's axis
  } else {
    yaw = Yaw(task_.KettleOrientation());  // fingers across the handle bar
  }
  return Nearest(yaw, M_PI, current);
}

bool KitchenExpert::WorkTarget(Eigen::Vector3d& target, double& yaw) const {
  const KitchenSubtask s = plan_[next_];
  const Eigen::Vector3d p = task_.GraspPoint(s);
  yaw = yaw_;
  if (s == KitchenSubtask::kKettle) {
    Eigen::Vector2d d = task_.KettleGoal().head<2>() - task_.KettlePosition().head<2>();
    if (d.norm() < kKettleTolerance) return false;
    if (d.norm() > kKettleStep) d *= kKettleStep / d.norm();
    target = task_.GripPosition();
    target.head<2>() += d;
    target.z() = work_z_;
    return true;
  }
  const double remaining = task_.SubtaskGoal(s)[0] - task_.JointValue(s);
  if (std::abs(remaining) < kJointTolerance) return false;
  if (s == KitchenSubtask::kSlideCabinet) {
    target = p + Eigen::Vector3d(std::copysign(std::min(std::abs(remaining), kWorkStep), remaining), 0, 0);
    target.z() = work_z_;
    return true;
  }
  const Eigen::Vector3d axis = task_.ObjectOrigin(s);
  const Eigen::Vector2d radial = (p - axis).head<2>();
  const double turn =
      std::copysign(std::min({std::abs(remaining), kWorkStep / radial.norm(), kMaxKnobTurn}), remaining);
  const Eigen::Vector2d moved = Eigen::Rotation2Dd(turn) * radial;
  target = Eigen::Vector3d(axis.x() + moved.x(), axis.y() + moved.y(), work_z_);
  yaw = Nearest(std::atan2(moved.y(), moved.x()), M_PI, yaw_);
  return true;
}

Eigen::VectorXd KitchenExpert::MoveTo(const Eigen::Vector3d& target, double yaw, double grip,
                                      double max_step, bool* reached) const {
  Eigen::Vector3d delta = target - task_.GripPosition();
  const Eigen::AngleAxisd turn = TurnToYaw(task_.GripOrientation(), yaw);
  if (reached != nullptr) *reached = delta.norm() < kPositionTolerance && turn.angle() < kYawTolerance;
  if (delta.norm() > max_step) delta *= max_step / delta.norm();
  return GripperAction(delta, turn.axis() * std::min(turn.angle(), kMaxTurn), grip);
}

Eigen::VectorXd KitchenExpert::Act() { return task_.CommandFromDelta(DeltaAct()); }

Eigen::VectorXd KitchenExpert::DeltaAct() {
  // Each pass either returns this step's action or, when the phase's goal is already met,
  // moves on to the next phase and plans again.
  for (int pass = 0; pass < 16; ++pass) {
    if (phase_ == Phase::kDone) {
      Eigen::VectorXd hold = Eigen::VectorXd::Zero(7);
      hold[6] = -1.0;
      return hold;
    }
    const KitchenSubtask s = plan_[next_];
    const Eigen::Vector3d grip = task_.GripPosition();
    const double current_yaw = Yaw(task_.GripOrientation());
    const Eigen::Vector3d handle = task_.GraspPoint(s);
    const Eigen::Vector3d staging = handle + kCabinetStandoff * task_.HandleOutward(s);
    bool reached = false;
    Eigen::VectorXd action;
    ++phase_steps_;
    switch (phase_) {
      case Phase::kRise:
        action = MoveTo({grip.x(), grip.y(), kTravelHeight}, current_yaw, -1.0, kTravelStep, &reached);
        if (reached) Enter(Phase::kTravel);
        break;
      case Phase::kTravel: {
        const Eigen::Vector3d xy = HighObject() ? staging : handle;
        action = MoveTo({xy.x(), xy.y(), kTravelHeight}, GraspYaw(), -1.0, kTravelStep, &reached);
        if (reached) Enter(HighObject() ? Phase::kClimb : Phase::kDescend);
        break;
      }
      case Phase::kClimb:
        action = MoveTo({staging.x(), staging.y(), handle.z() + kAbove}, GraspYaw(), -1.0, kTravelStep,
                        &reached);
        if (reached) Enter(Phase::kEnter);
        break;
      case Phase::kEnter:
        action = MoveTo({handle.x(), handle.y(), handle.z() + kAbove}, GraspYaw(), -1.0, kDescentStep,
                        &reached);
        if (reached) Enter(Phase::kDescend);
        break;
      case Phase::kDescend:
        action = MoveTo(handle, GraspYaw(), -1.0, kDescentStep, &reached);
        if (reached) {
          yaw_ = current_yaw;
          work_z_ = grip.z();
          Enter(Phase::kClose);
        }
        break;
      case Phase::kClose:
        action = MoveTo(grip, current_yaw, 1.0, 0.0);
        reached = phase_steps_ > kGripSteps;
        if (reached) Enter(Phase::kWork);
        break;
      case Phase::kWork: {
        Eigen::Vector3d target;
        double yaw = 0.0;
        if (phase_steps_ <= kMaxWorkSteps && WorkTarget(target, yaw)) {
          action = MoveTo(target, yaw, 1.0, kTravelStep);
        } else {
          reached = true;
          Enter(Phase::kOpen);
        }
        break;
      }
      case Phase::kOpen:
        action = MoveTo(grip, current_yaw, -1.0, 0.0);
        reached = phase_steps_ > kGripSteps;
        if (reached) {
          lift_target_ = HighObject() ? Eigen::Vector3d(grip + Eigen::Vector3d(0, 0, kAbove))
                                      : Eigen::Vector3d(grip.x(), grip.y(), kTravelHeight);
          Enter(Phase::kLift);
        }
        break;
      case Phase::kLift:
        action = MoveTo(lift_target_, current_yaw, -1.0, kDescentStep, &reached);
        if (reached) {
          if (HighObject()) {
            lift_target_ += kCabinetStandoff * task_.HandleOutward(s);
            Enter(Phase::kBack);
          } else {
            ++next_;
            StartSubtask();
          }
        }
        break;
      case Phase::kBack:
        action = MoveTo(lift_target_, current_yaw, -1.0, kTravelStep, &reached);
        if (reached) {
          ++next_;
          StartSubtask();
        }
        break;
      case Phase::kDone:
        break;
    }
    if (!reached) return action;
  }
  return task_.DeltaHoldAction();
}

}  // namespace sgad
