#pragma once

// One optimization step of a diffusion policy: the scheduler turns clean chunks into a
// training batch, the network's loss and gradient are computed over batch shards in
// parallel (OpenMP), then AdamW and the EMA update the weights.

#include <memory>
#include <vector>

#include "training/adamw.h"
#include "model/denoiser.h"
#include "training/ema.h"
#include "model/policy_config.h"
#include "model/scheduler.h"

namespace sgad {

/// Network, scheduler, optimizer and EMA of one training run. Results are deterministic
/// for a given config and inputs: the number of shards is fixed by the config, not by
/// the machine. Not thread-safe (it parallelizes internally).
class Learner {
 public:
  /// A freshly initialized network (seeded by train.seed) for `policy`'s shape.
  Learner(const PolicyConfig& policy, const TrainConfig& train);
  ~Learner();

  /// Loss of a batch: x0 (D*H x B) normalized clean trajectories (D = step_dim(): the
  /// actions, or each step [action; observation]), obs (O*To x B) normalized observation
  /// histories (the network's conditioning, or the inpainted steps); noise drawn from
  /// `rng`. Writes the gradient if `grad`.
  double LossAndGradient(const Matrix& x0, const Matrix& obs, Rng& rng, Vector* grad);
  /// Loss of a batch without a gradient (current weights, not the EMA).
  double Loss(const Matrix& x0, const Matrix& obs, Rng& rng);
  /// One training step at learning rate `lr`; returns the batch loss before the update.
  double Step(const Matrix& x0, const Matrix& obs, double lr, Rng& rng);

  /// The network (current weights).
  Denoiser& network() { return *network_; }
  /// See network().
  const Denoiser& network() const { return *network_; }
  /// The scheduler defining the training target.
  const Scheduler& scheduler() const { return *scheduler_; }
  /// The optimizer; its step() counts the updates done.
  AdamW& optimizer() { return optimizer_; }
  /// See optimizer().
  const AdamW& optimizer() const { return optimizer_; }
  /// The EMA weights.
  Ema& ema() { return ema_; }
  /// See ema().
  const Ema& ema() const { return ema_; }

 private:
  struct Shard;
  std::unique_ptr<Denoiser> network_;
  std::unique_ptr<Scheduler> scheduler_;
  AdamW optimizer_;
  Ema ema_;
  std::vector<std::unique_ptr<Shard>> shards_;
  PolicyConfig policy_;
  Vector predicted_rows_;  // loss mask when inpainting, else empty
  TrainingBatch batch_;
  Vector grad_;
};

}  // namespace sgad
