#include "simulator/tasks/push_t/push_t_expert.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {
namespace {

constexpr double kGap = 8.0;             // approach stand-off from the contact (mm)
constexpr double kMaxAdvance = 20.0;     // agent lead into the block per step (mm)
constexpr double kCarrot = 40.0;         // approach waypoint spacing (mm)
constexpr double kDetourStep = 0.5;      // rad of the detour circle per step
constexpr double kSwitchRatio = 0.5;     // keep a contact while its score >= ratio * best
constexpr double kFirstContactRatio = 0.5;  // preferred side must reach ratio * best
constexpr int kRetreatSteps = 2;
constexpr double kContactSpacing = 5.0;  // mm between sampled contact points
constexpr int kInterceptLead = 180;  // under drift: steps until the planned interception
constexpr double kDriftLeadSteps = 2.0;  // PD lag (kd/kp = 0.2 s) in control steps
constexpr double kSettleCoverage = 0.975;  // under drift: stop pushing above this coverage
constexpr double kDisturbedCoverage = 0.95;  // ... and resume below this one

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d Rotate(double theta, const Eigen::Vector2d& v) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

double MinDistance(const Eigen::Vector2d& p, const std::vector<ConvexPolygon>& pieces) {
  double d = 1e18;
  for (const ConvexPolygon& piece : pieces) d = std::min(d, DistanceToConvex(p, piece));
  return d;
}

}  // namespace

PushTExpert::PushTExpert(const PushT& task, const ExpertConfig& config)
    : TaskExpert(task, config) {
  // Mass properties of the uniform 1 kg T, from its pieces.
  double area = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  const std::vector<ConvexPolygon> local = PushTLocalShape();
  for (const ConvexPolygon& p : local) {
    const double a = SignedArea(p);
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& v : p) c += v / static_cast<double>(p.size());
    area += a;
    moment += a * c;
  }
  com_local_ = moment / area;
  inertia_ = 0.0;
  for (const ConvexPolygon& p : local) {
    const double w = p[1].x() - p[0].x(), h = p[2].y() - p[1].y();
    const Eigen::Vector2d c = 0.5 * (p[0] + p[2]);
    const double m = w * h / area;
    inertia_ += m * (w * w + h * h) / 12.0 + m * (c - com_local_).squaredNorm();
  }
  gyration_ = std::sqrt(inertia_);
  // The T's outline, counter-clockwise, and contact points sampled along its edges where
  // the agent disk fits without touching any other part of the T.
  const std::vector<Eigen::Vector2d> outline = {{-60, 0},  {60, 0},    {60, 30},  {15, 30},
                                                {15, 120}, {-15, 120}, {-15, 30}, {-60, 30}};
  double reach = 0.0;
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d a = outline[i], b = outline[(i + 1) % outline.size()];
    reach = std::max(reach, (a - com_local_).norm());
    const double length = (b - a).norm();
    const Eigen::Vector2d dir = (b - a) / length;
    const Eigen::Vector2d normal(dir.y(), -dir.x());
    const int n = static_cast<int>(std::floor(length / kContactSpacing));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d point = a + dir * (kContactSpacing * (k + 0.5));
      if (MinDistance(point + normal * kPushTAgentRadius, local) >
          kPushTAgentRadius - 1e-6) {
        contacts_.push_back({point, normal});
      }
    }
  }
  if (contacts_.empty()) throw std::logic_error("PushTExpert: no contact points on the T");
  detour_radius_ = reach + kPushTAgentRadius + 12.0;
}

void PushTExpert::Reset(uint64_t seed) {
  rng_.seed(seed);
  std::bernoulli_distribution left(config_.mode_balance);
  std::bernoulli_distribution ccw(0.5);
  prefer_left_ = left(rng_);
  detour_sign_ = ccw(rng_) ? 1.0 : -1.0;
  phase_ = Phase::kApproach;
  contact_ = -1;
  retreat_steps_ = 0;
  detour_ = 0.0;
  pushed_ = false;
  mode_.clear();
  intercept_step_ = -1;
  settle_step_ = 0;
}

PushTExpert::Evaluation PushTExpert::Evaluate(const Contact& c, const Pose2& block,
                                              const Pose2& goal) const {
  const Eigen::Vector2d r = c.point - com_local_;
  const Eigen::Vector2d d = -c.normal;  // the push direction, local frame
  const double torque = Cross(r, d);
  Eigen::Vector3d error;
  error.head<2>() = goal.Apply(com_local_) - block.Apply(com_local_);
  error[2] = gyration_ * WrapAngle(goal.theta - block.theta);
  Eigen::Vector3d twist;  // per unit impulse, in the error metric
  twist.head<2>() = Rotate(block.theta, d);
  twist[2] = gyration_ * torque / inertia_;
  const double along = twist.dot(error);
  Evaluation e;
  e.score = along / twist.norm();
  // Contact-point normal speed per unit impulse is 1/m + torque^2/I (m = 1).
  e.advance = (1.0 + torque * torque / inertia_) * along / twist.squaredNorm();
  return e;
}

int PushTExpert::ChooseContact(const Pose2& block, const Pose2& goal, bool first) const {
  int best = 0, best_side = -1;
  double best_score = -1e18, best_side_score = -1e18;
  std::vector<double> scores(contacts_.size());
  for (size_t i = 0; i < contacts_.size(); ++i) {
    // Contacts whose stand-off point lies outside the action space cannot be reached
    // (the block is against a wall there).
    const Eigen::Vector2d pre =
        block.Apply(contacts_[i].point + contacts_[i].normal * (kPushTAgentRadius + kGap));
    const bool reachable = (pre.array() >= 0.0).all() && (pre.array() <= kPushTWorkspace).all();
    scores[i] = reachable ? Evaluate(contacts_[i], block, goal).score : -1e9;
    if (scores[i] > best_score) {
      best_score = scores[i];
      best = static_cast<int>(i);
    }
  }
  if (!first) return best;
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const double x = contacts_[i].point.x();
    const bool on_side = prefer_left_ ? x < 0.0 : x > 0.0;
    if (on_side && scores[i] > best_side_score) {
      best_side_score = scores[i];
      best_side = static_cast<int>(i);
    }
  }
  return (best_side >= 0 && best_side_score >= kFirstContactRatio * best_score) ? best_side : best;
}

bool PushTExpert::SegmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                               const Pose2& block, double clearance) const {
  const std::vector<ConvexPolygon> pieces = PushTShape(block);
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 2.0)));
  for (int i = 0; i <= n; ++i) {
    if (MinDistance(a + (b - a) * (static_cast<double>(i) / n), pieces) < clearance) return false;
  }
  return true;
}

Eigen::Vector2d PushTExpert::ApproachTarget(const Eigen::Vector2d& agent,
                                            const Eigen::Vector2d& pre, const Pose2& block) {
  if (SegmentClear(agent, pre, block, kPushTAgentRadius + 2.0)) {
    detour_ = 0.0;
    const Eigen::Vector2d delta = pre - agent;
    const double dist = delta.norm();
    return dist <= kCarrot ? pre : Eigen::Vector2d(agent + delta * (kCarrot / dist));
  }
  // Go around the block on a circle about its COM. A detour keeps its direction until the
  // path is clear; it starts in the preferred one unless that one's first waypoint leaves
  // the workspace (the block is near a wall) and the other's does not.
  const Eigen::Vector2d com = block.Apply(com_local_);
  const double from = std::atan2(agent.y() - com.y(), agent.x() - com.x());
  const double to = std::atan2(pre.y() - com.y(), pre.x() - com.x());
  const double delta = WrapAngle(to - from);
  const double preferred = pushed_ ? (delta >= 0.0 ? 1.0 : -1.0) : detour_sign_;
  auto waypoint = [&](double sign) {
    double remaining = delta;
    if (remaining * sign < 0.0) remaining += sign * 2.0 * M_PI;
    const double angle = from + sign * std::min(std::abs(remaining), kDetourStep);
    return Eigen::Vector2d(com + detour_radius_ * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  };
  auto inside = [](const Eigen::Vector2d& p) {
    return (p.array() >= kPushTAgentRadius).all() &&
           (p.array() <= kPushTWorkspace - kPushTAgentRadius).all();
  };
  if (detour_ == 0.0) {
    detour_ = (!inside(waypoint(preferred)) && inside(waypoint(-preferred))) ? -preferred : preferred;
  }
  return waypoint(detour_);
}

Eigen::Vector2d PushTExpert::BlockDrift() const {
  const DriftConfig& d = task_.config().drift;
  return d.target == "block" ? Eigen::Vector2d(d.velocity_x, d.velocity_y)
                             : Eigen::Vector2d::Zero();
}

Pose2 PushTExpert::PlanTarget() {
  const DriftConfig& drift = task_.config().drift;
  if (!drift.Active()) return task_.GoalPose();
  const int now = task_.StepCount();
  if (intercept_step_ < now) intercept_step_ = now + kInterceptLead;
  const int remaining = intercept_step_ - now;
  if (drift.target == "goal") return task_.PredictGoal(remaining);
  // Block drift: the pose from which the drift alone carries the block onto the goal at
  // the interception step. It moves with the drift, so drift adds no error while pushing.
  Pose2 target = task_.GoalPose();
  const Eigen::Vector2d v = BlockDrift();
  target.x -= remaining * v.x();
  target.y -= remaining * v.y();
  return target;
}

Eigen::VectorXd PushTExpert::Act() {
  const Pose2 block = task_.BlockPose();
  const Pose2 goal = PlanTarget();
  const Eigen::Vector2d agent = task_.AgentPosition();
  const Eigen::Vector2d com = block.Apply(com_local_);
  const int now = task_.StepCount();
  const bool drifting = task_.config().drift.Active();

  if (phase_ == Phase::kWait) {
    // The block should drift along the planned path; resume when it was disturbed, or
    // when the interception is over without success.
    const Eigen::Vector2d moved = BlockDrift() * static_cast<double>(now - settle_step_);
    const Pose2 expected{settled_pose_.x + moved.x(), settled_pose_.y + moved.y(), settled_pose_.theta};
    const bool missed = now > intercept_step_;
    if (PushTCoverage(block, expected) < kDisturbedCoverage || missed) {
      phase_ = Phase::kApproach;
      contact_ = -1;
    } else {
      // Wait out of the way: upstream of a drifting block, else straight out from it.
      Eigen::Vector2d dir = BlockDrift().norm() > 0.0 ? Eigen::Vector2d(-BlockDrift().normalized())
                                                      : Eigen::Vector2d(agent - com);
      if (dir.norm() < 1e-9) dir = Eigen::Vector2d(1.0, 0.0);
      const Eigen::Vector2d spot = com + dir.normalized() * (detour_radius_ + 10.0);
      return ApproachTarget(agent, spot, block).cwiseMax(0.0).cwiseMin(kPushTWorkspace);
    }
  }
  if (drifting && phase_ == Phase::kPush && PushTCoverage(block, goal) > kSettleCoverage) {
    phase_ = Phase::kWait;
    settled_pose_ = block;
    settle_step_ = now;
    return (agent + (agent - com).normalized() * (kGap + 10.0)).cwiseMax(0.0).cwiseMin(kPushTWorkspace);
  }

  if (contact_ < 0) contact_ = ChooseContact(block, goal, !pushed_);
  if (phase_ != Phase::kRetreat) {
    // Switch when another contact is clearly better than the current one.
    const int best = ChooseContact(block, goal, !pushed_);
    const double current = Evaluate(contacts_[contact_], block, goal).score;
    const double top = Evaluate(contacts_[best], block, goal).score;
    if (best != contact_ && (current < kSwitchRatio * top || current <= 0.0)) {
      if (phase_ == Phase::kPush) {
        phase_ = Phase::kRetreat;
        retreat_steps_ = kRetreatSteps;
      }
      contact_ = best;
    }
  }

  const Contact& c = contacts_[contact_];
  Eigen::Vector2d target;
  switch (phase_) {
    case Phase::kWait:  // handled above
    case Phase::kRetreat: {
      target = agent + (agent - com).normalized() * (kGap + 10.0);
      if (--retreat_steps_ <= 0) phase_ = Phase::kApproach;
      break;
    }
    case Phase::kApproach: {
      const Eigen::Vector2d pre = block.Apply(c.point + c.normal * (kPushTAgentRadius + kGap));
      if ((agent - pre).norm() < 3.0 + kDriftLeadSteps * BlockDrift().norm()) {
        phase_ = Phase::kPush;
        if (!pushed_) {
          pushed_ = true;
          mode_ = c.point.x() < 0.0 ? "left" : "right";
        }
      } else {
        target = ApproachTarget(agent, pre, block) + kDriftLeadSteps * BlockDrift();
        break;
      }
      [[fallthrough]];
    }
    case Phase::kPush: {
      const Evaluation e = Evaluate(c, block, goal);
      const double advance = std::clamp(e.advance, 0.0, kMaxAdvance);
      target = block.Apply(c.point + c.normal * kPushTAgentRadius) -
               Rotate(block.theta, c.normal) * advance + kDriftLeadSteps * BlockDrift();
      break;
    }
  }
  return target.cwiseMax(0.0).cwiseMin(kPushTWorkspace);
}

}  // namespace sgad
