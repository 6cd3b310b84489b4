#include "simulator/tasks/block_push/block_push.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace sgad {
namespace internal {
extern const char kBlockPushModelXml[];  // block_push.xml, embedded at build time
}  // namespace internal

namespace {

const Eigen::Vector2d kLow(kBlockPushWorkspaceX0, kBlockPushWorkspaceY0);
const Eigen::Vector2d kHigh(kBlockPushWorkspaceX1, kBlockPushWorkspaceY1);

}  // namespace

BlockPush::BlockPush(const TaskConfig& config)
    : Task(LoadModelFromString(internal::kBlockPushModelXml, "block_push.xml"), config,
           {"block_push", kBlockPushControlHz, kBlockPushHorizon}) {
  const char* blocks[2] = {"block_x", "block2_x"};
  const char* targets[2] = {"target", "target2"};
  for (int i = 0; i < 2; ++i) {
    const int j = ObjectId(mjOBJ_JOINT, blocks[i]);
    block_qpos_[i] = model_->jnt_qposadr[j];
    block_dof_[i] = model_->jnt_dofadr[j];
    target_mocap_[i] = model_->body_mocapid[ObjectId(mjOBJ_BODY, targets[i])];
    if (target_mocap_[i] < 0) throw std::logic_error("block_push model: target is not mocap");
    targets_[i] = Eigen::Vector2d(0.5, i == 0 ? -0.15 : 0.15);
  }
  const int pusher = ObjectId(mjOBJ_JOINT, "pusher_x");
  pusher_qpos_ = model_->jnt_qposadr[pusher];
  pusher_dof_ = model_->jnt_dofadr[pusher];
  CheckConfig();
}

std::vector<ObsKey> BlockPush::ObservationKeys() const {
  return {{"block_translation", 2},  {"block_orientation", 1},
          {"block2_translation", 2}, {"block2_orientation", 1},
          {"effector_translation", 2}, {"effector_target_translation", 2},
          {"target_translation", 2}, {"target_orientation", 1},
          {"target2_translation", 2}, {"target2_orientation", 1}};
}

Eigen::VectorXd BlockPush::Observation() const {
  // A block is a square: its orientation is observed modulo its quarter-turn symmetry,
  // so two poses that look alike are observed alike.
  const auto seen = [](Eigen::Vector3d pose) {
    pose.z() = std::remainder(pose.z(), M_PI_2);
    return pose;
  };
  Eigen::VectorXd obs(16);
  obs << seen(BlockPose(0)), seen(BlockPose(1)), EffectorPosition(), effector_target_, targets_[0],
      target_yaw_[0], targets_[1], target_yaw_[1];
  return obs;
}

Eigen::VectorXd BlockPush::ActionLow() const { return kLow; }
Eigen::VectorXd BlockPush::ActionHigh() const { return kHigh; }

int BlockPush::BlocksInTargets() const {
  // The best one-to-one assignment of blocks to targets.
  int best = 0;
  for (int swap = 0; swap < 2; ++swap) {
    int n = 0;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d block = BlockPose(i).head<2>();
      if ((block - targets_[swap ? 1 - i : i]).norm() < kBlockPushTolerance) ++n;
    }
    best = std::max(best, n);
  }
  return best;
}

Eigen::Vector3d BlockPush::BlockPose(int i) const {
  if (i < 0 || i > 1) throw std::out_of_range("block_push: block index " + std::to_string(i));
  const double* q = data_->qpos + block_qpos_[i];
  return {q[0], q[1], std::remainder(q[2], 2.0 * M_PI)};
}

Eigen::Vector2d BlockPush::EffectorPosition() const {
  return {data_->qpos[pusher_qpos_], data_->qpos[pusher_qpos_ + 1]};
}

void BlockPush::Place(const Eigen::Vector3d& block, const Eigen::Vector3d& block2,
                      const Eigen::Vector2d& effector, const Eigen::Vector2d& target,
                      const Eigen::Vector2d& target2) {
  const Eigen::Vector3d poses[2] = {block, block2};
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) data_->qpos[block_qpos_[i] + k] = poses[i][k];
  }
  data_->qpos[pusher_qpos_] = effector.x();
  data_->qpos[pusher_qpos_ + 1] = effector.y();
  effector_target_ = effector;
  targets_[0] = target;
  targets_[1] = target2;
  mju_zero(data_->qvel, model_->nv);
  SyncTargetMocaps();
  mj_forward(model_.get(), data_.get());
}

void BlockPush::DoReset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  std::uniform_real_distribution<double> small(-0.01, 0.01);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  const Eigen::Vector3d block(0.3 + jitter(rng), -0.07 + jitter(rng), yaw(rng));
  const Eigen::Vector3d block2(0.3 + jitter(rng), 0.07 + jitter(rng), yaw(rng));
  const Eigen::Vector2d effector(0.15 + small(rng), small(rng));
  const Eigen::Vector2d target(0.5 + jitter(rng), -0.15 + jitter(rng));
  const Eigen::Vector2d target2(0.5 + jitter(rng), 0.15 + jitter(rng));
  target_yaw_[0] = yaw(rng);
  target_yaw_[1] = yaw(rng);
  Place(block, block2, effector, target, target2);
}

void BlockPush::DoControlStep(const Eigen::VectorXd& action) {
  const Eigen::Vector2d start = EffectorPosition();
  const Eigen::Vector2d move = (action.head<2>() - effector_target_)
                                   .cwiseMax(-kBlockPushMaxStep)
                                   .cwiseMin(kBlockPushMaxStep);
  effector_target_ = (effector_target_ + move).cwiseMax(kLow).cwiseMin(kHigh);
  const int n = Substeps();
  const double dt = model_->opt.timestep;
  for (int s = 1; s <= n; ++s) {
    // Kinematic pusher on a straight line to its target; quasi-static blocks.
    const Eigen::Vector2d p = start + (effector_target_ - start) * (static_cast<double>(s) / n);
    const Eigen::Vector2d v = (p - EffectorPosition()) / dt;
    mju_zero(data_->qvel, model_->nv);
    data_->qvel[pusher_dof_] = v.x();
    data_->qvel[pusher_dof_ + 1] = v.y();
    PhysicsStep();
    data_->qpos[pusher_qpos_] = p.x();
    data_->qpos[pusher_qpos_ + 1] = p.y();
  }
  mju_zero(data_->qvel, model_->nv);
  mj_forward(model_.get(), data_.get());
}

Eigen::VectorXd BlockPush::ExtraState() const {
  Eigen::VectorXd extra(8);
  extra << targets_[0], target_yaw_[0], targets_[1], target_yaw_[1], effector_target_;
  return extra;
}

void BlockPush::SetExtraState(const Eigen::VectorXd& extra) {
  targets_[0] = extra.segment<2>(0);
  target_yaw_[0] = extra[2];
  targets_[1] = extra.segment<2>(3);
  target_yaw_[1] = extra[5];
  effector_target_ = extra.segment<2>(6);
  SyncTargetMocaps();
}

void BlockPush::AddEnvKwargs(Json& kwargs) const {
  kwargs["units"] = "m";
  kwargs["tolerance"] = kBlockPushTolerance;
  kwargs["max_step"] = kBlockPushMaxStep;
}

void BlockPush::SyncTargetMocaps() {
  for (int i = 0; i < 2; ++i) {
    double* pos = data_->mocap_pos + 3 * target_mocap_[i];
    double* quat = data_->mocap_quat + 4 * target_mocap_[i];
    pos[0] = targets_[i].x();
    pos[1] = targets_[i].y();
    quat[0] = std::cos(0.5 * target_yaw_[i]);
    quat[1] = quat[2] = 0.0;
    quat[3] = std::sin(0.5 * target_yaw_[i]);
  }
}

}  // namespace sgad
