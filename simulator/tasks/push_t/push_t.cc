#include "simulator/tasks/push_t/push_t.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace sgad {
namespace internal {
extern const char kPushTModelXml[];  // push_t.xml, embedded at build time
}  // namespace internal

Pose2 PushTDefaultGoal() { return Pose2{256.0, 256.0, M_PI / 4.0}; }

std::vector<ConvexPolygon> PushTLocalShape() {
  return {Rectangle(-60.0, 0.0, 60.0, 30.0), Rectangle(-15.0, 30.0, 15.0, 120.0)};
}

std::vector<ConvexPolygon> PushTShape(const Pose2& pose) {
  std::vector<ConvexPolygon> pieces = PushTLocalShape();
  for (ConvexPolygon& p : pieces) p = Transform(p, pose);
  return pieces;
}

std::vector<Eigen::Vector2d> PushTLocalKeypoints() {
  // Bar corners, stem top corners, and points on the T's axis of symmetry.
  return {{-60.0, 0.0},  {60.0, 0.0}, {-60.0, 30.0}, {60.0, 30.0}, {-15.0, 120.0},
          {15.0, 120.0}, {0.0, 15.0}, {0.0, 75.0},   {0.0, 120.0}};
}

double PushTCoverage(const Pose2& block, const Pose2& goal) {
  return IntersectionArea(PushTShape(block), PushTShape(goal)) / kPushTGoalArea;
}

namespace {

int JointQpos(const mjModel& m, const char* name) {
  const int id = mj_name2id(&m, mjOBJ_JOINT, name);
  if (id < 0) throw std::logic_error(std::string("push_t model: missing joint ") + name);
  return m.jnt_qposadr[id];
}

int JointDof(const mjModel& m, const char* name) {
  const int id = mj_name2id(&m, mjOBJ_JOINT, name);
  if (id < 0) throw std::logic_error(std::string("push_t model: missing joint ") + name);
  return m.jnt_dofadr[id];
}

/// Reflects coordinate `v` into [lo, hi]; flips `sign` when it bounced.
void Reflect(double lo, double hi, double& v, double& sign) {
  if (v > hi) {
    v = 2.0 * hi - v;
    sign = -sign;
  } else if (v < lo) {
    v = 2.0 * lo - v;
    sign = -sign;
  }
}

}  // namespace

PushT::PushT(const TaskConfig& config)
    : Task(LoadModelFromString(internal::kPushTModelXml, "push_t.xml"), config,
           {"push_t", kPushTControlHz, kPushTHorizon}),
      goal_(PushTDefaultGoal()) {
  block_qpos_ = JointQpos(*model_, "block_x");
  block_dof_ = JointDof(*model_, "block_x");
  agent_qpos_ = JointQpos(*model_, "agent_x");
  agent_dof_ = JointDof(*model_, "agent_x");
  const int goal_body = mj_name2id(model_.get(), mjOBJ_BODY, "goal");
  if (goal_body < 0 || model_->body_mocapid[goal_body] < 0) {
    throw std::logic_error("push_t model: missing mocap body 'goal'");
  }
  goal_mocap_ = model_->body_mocapid[goal_body];
  CheckConfig();
}

std::vector<ObsKey> PushT::ObservationKeys() const {
  std::vector<ObsKey> keys = {{"keypoint", 18}, {"agent_pos", 2}};
  if (config_.drift.target == "goal") keys.push_back({"goal_pose", 3});
  return keys;
}

Eigen::VectorXd PushT::Observation() const {
  Eigen::VectorXd obs(ObservationSize());
  const Pose2 block = BlockPose();
  int i = 0;
  for (const Eigen::Vector2d& k : PushTLocalKeypoints()) {
    obs.segment<2>(i) = block.Apply(k);
    i += 2;
  }
  obs.segment<2>(i) = AgentPosition();
  i += 2;
  if (config_.drift.target == "goal") obs.segment<3>(i) << goal_.x, goal_.y, goal_.theta;
  return obs;
}

Eigen::VectorXd PushT::ActionLow() const { return Eigen::Vector2d::Zero(); }
Eigen::VectorXd PushT::ActionHigh() const { return Eigen::Vector2d::Constant(kPushTWorkspace); }

Eigen::VectorXd PushT::HoldAction() const {
  return AgentPosition().cwiseMax(0.0).cwiseMin(kPushTWorkspace);
}

double PushT::Reward() const {
  return std::clamp(Coverage() / kPushTSuccessCoverage, 0.0, 1.0);
}

bool PushT::Success() const { return Coverage() > kPushTSuccessCoverage; }

Eigen::Vector2d PushT::DriftTargetPosition(const std::string& target) const {
  if (target == "block") {
    const Pose2 b = BlockPose();
    return {b.x, b.y};
  }
  if (target == "goal") return {goal_.x, goal_.y};
  throw std::invalid_argument("push_t: unknown drift target '" + target +
                              "'; valid targets: block, goal");
}

Pose2 PushT::BlockPose() const {
  const double* q = data_->qpos + block_qpos_;
  return Pose2{q[0], q[1], q[2]};
}

Eigen::Vector2d PushT::AgentPosition() const {
  return {data_->qpos[agent_qpos_], data_->qpos[agent_qpos_ + 1]};
}

Eigen::Vector2d PushT::AgentVelocity() const {
  return {data_->qvel[agent_dof_], data_->qvel[agent_dof_ + 1]};
}

Pose2 PushT::PredictGoal(int steps) const {
  if (config_.drift.target != "goal" || !config_.drift.Active()) return goal_;
  Pose2 goal = goal_;
  Eigen::Vector2d sign = goal_drift_sign_;
  for (int i = 0; i < steps; ++i) AdvanceGoal(goal, sign);
  return goal;
}

void PushT::AdvanceGoal(Pose2& goal, Eigen::Vector2d& sign) const {
  goal.x += sign.x() * config_.drift.velocity_x;
  goal.y += sign.y() * config_.drift.velocity_y;
  Reflect(kPushTGoalDriftMin, kPushTGoalDriftMax, goal.x, sign.x());
  Reflect(kPushTGoalDriftMin, kPushTGoalDriftMax, goal.y, sign.y());
}

void PushT::Place(const Pose2& block, const Eigen::Vector2d& agent, const Pose2& goal) {
  double* q = data_->qpos;
  q[block_qpos_] = block.x;
  q[block_qpos_ + 1] = block.y;
  q[block_qpos_ + 2] = block.theta;
  q[agent_qpos_] = agent.x();
  q[agent_qpos_ + 1] = agent.y();
  mju_zero(data_->qvel, model_->nv);
  goal_ = goal;
  SyncGoalMocap();
  mj_forward(model_.get(), data_.get());
}

int PushT::DefaultHorizon() const {
  return config_.drift.Active() ? kPushTDriftHorizon : kPushTHorizon;
}

void PushT::DoReset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> agent_xy(50.0, 450.0);
  std::uniform_real_distribution<double> block_xy(100.0, 400.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  goal_drift_sign_ = Eigen::Vector2d(1.0, 1.0);
  const Pose2 goal = PushTDefaultGoal();
  // Resample the rare draws where the agent starts inside the block or the episode would
  // start already solved (the reference lets physics resolve the first, ends at once on
  // the second).
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Eigen::Vector2d agent(agent_xy(rng), agent_xy(rng));
    const double bx = block_xy(rng), by = block_xy(rng);
    const Pose2 block{bx, by, angle(rng)};
    double clearance = 1e9;
    for (const ConvexPolygon& piece : PushTShape(block)) {
      clearance = std::min(clearance, DistanceToConvex(agent, piece));
    }
    if (clearance > kPushTAgentRadius + 1.0 &&
        PushTCoverage(block, goal) <= kPushTSuccessCoverage) {
      Place(block, agent, goal);
      return;
    }
  }
  throw std::logic_error("push_t: no valid initial state in 1000 draws");
}

void PushT::DoControlStep(const Eigen::VectorXd& action) {
  const double dt = model_->opt.timestep;
  const Eigen::Vector2d target = action.head<2>();
  for (int s = 0, n = Substeps(); s < n; ++s) {
    // Kinematic PD agent (semi-implicit Euler like pymunk): its trajectory is ours, and
    // the block's contact impulse cannot change it, so position and velocity are
    // overwritten after MuJoCo's step. The quasi-static block starts every physics step
    // at rest (the reference's space damping of 0).
    Eigen::Vector2d v = AgentVelocity();
    v += dt * (kPushTKp * (target - AgentPosition()) - kPushTKd * v);
    const Eigen::Vector2d p = AgentPosition() + dt * v;
    mju_zero(data_->qvel, model_->nv);
    data_->qvel[agent_dof_] = v.x();
    data_->qvel[agent_dof_ + 1] = v.y();
    PhysicsStep();
    data_->qpos[agent_qpos_] = p.x();
    data_->qpos[agent_qpos_ + 1] = p.y();
    data_->qvel[agent_dof_] = v.x();
    data_->qvel[agent_dof_ + 1] = v.y();
  }
  for (int i = 0; i < 3; ++i) data_->qvel[block_dof_ + i] = 0.0;
  mj_forward(model_.get(), data_.get());
}

void PushT::ApplyDrift(const std::string& target, double dx, double dy) {
  if (target == "block") {
    data_->qpos[block_qpos_] += dx;
    data_->qpos[block_qpos_ + 1] += dy;
  } else if (target == "goal") {
    AdvanceGoal(goal_, goal_drift_sign_);
    SyncGoalMocap();
  } else {
    throw std::invalid_argument("push_t: unknown drift target '" + target + "'");
  }
}

Eigen::VectorXd PushT::ExtraState() const {
  Eigen::VectorXd extra(5);
  extra << goal_.x, goal_.y, goal_.theta, goal_drift_sign_.x(), goal_drift_sign_.y();
  return extra;
}

void PushT::SetExtraState(const Eigen::VectorXd& extra) {
  goal_ = Pose2{extra[0], extra[1], extra[2]};
  goal_drift_sign_ = extra.segment<2>(3);
  SyncGoalMocap();
}

void PushT::AddEnvKwargs(Json& kwargs) const {
  kwargs["units"] = "mm";
  kwargs["agent_radius"] = kPushTAgentRadius;
  kwargs["success_coverage"] = kPushTSuccessCoverage;
}

void PushT::SyncGoalMocap() {
  double* pos = data_->mocap_pos + 3 * goal_mocap_;
  double* quat = data_->mocap_quat + 4 * goal_mocap_;
  pos[0] = goal_.x;
  pos[1] = goal_.y;
  quat[0] = std::cos(0.5 * goal_.theta);
  quat[1] = 0.0;
  quat[2] = 0.0;
  quat[3] = std::sin(0.5 * goal_.theta);
}

}  // namespace sgad
