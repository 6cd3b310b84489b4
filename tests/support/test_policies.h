#pragma once

// Policies for tests: small untrained ones (their samples are arbitrary but deterministic,
// which is all shape, alignment and determinism properties need), and toy ones trained on
// drawn data. Header-only, test code only.

#include <cstdint>
#include <functional>
#include <string>

#include "training/adamw.h"
#include "training/learner.h"
#include "model/policy.h"

namespace sgad::testing {

/// Sizes and scheduler of a small test policy with a one-block network.
struct SmallPolicySpec {
  int action_dim = 2;
  int horizon = 16;
  int obs_horizon = 2;
  int obs_dim = 3;
  int action_horizon = 8;
  int hidden_dim = 32;
  std::string scheduler = "ddim";
  int steps = 10;  ///< DDIM, EDM and flow-matching steps; 0: each scheduler's default
  uint64_t seed = 3;
  std::vector<std::string> obs_keys;  ///< named observation keys (sizes summing to obs_dim)
};

/// A tiny policy's spec: A=2, H=4, O=3, To=2, h=2, a 16-wide network and the scheduler's
/// default steps.
inline SmallPolicySpec TinyPolicySpec(const std::string& scheduler) {
  SmallPolicySpec spec;
  spec.horizon = 4;
  spec.obs_horizon = 2;
  spec.action_horizon = 2;
  spec.obs_dim = 3;
  spec.action_dim = 2;
  spec.hidden_dim = 16;
  spec.scheduler = scheduler;
  spec.steps = 0;
  return spec;
}

/// The policy config of `spec`.
inline PolicyConfig SmallPolicyConfig(const SmallPolicySpec& spec) {
  PolicyConfig c;
  c.horizon = spec.horizon;
  c.obs_horizon = spec.obs_horizon;
  c.action_horizon = spec.action_horizon;
  c.obs_dim = spec.obs_dim;
  c.obs_keys = spec.obs_keys;
  c.action_dim = spec.action_dim;
  c.network.hidden_dim = spec.hidden_dim;
  c.network.num_blocks = 1;
  c.network.time_embed_dim = 8;
  c.scheduler.type = spec.scheduler;
  if (spec.steps > 0) {
    c.scheduler.diffusion.ddim_steps = spec.steps;
    c.scheduler.edm.num_steps = spec.steps;
    c.scheduler.flow.num_steps = spec.steps;
  }
  return c;
}

/// An untrained policy of `spec`: observations normalized from [-1, 1], actions from
/// [0, action_max] in every dimension.
inline Policy SmallUntrainedPolicy(const SmallPolicySpec& spec, double action_max = 512.0) {
  const PolicyConfig c = SmallPolicyConfig(spec);
  Normalizer obs(Eigen::VectorXd::Constant(spec.obs_dim, -1), Eigen::VectorXd::Constant(spec.obs_dim, 1));
  Normalizer act(Eigen::VectorXd::Zero(spec.action_dim),
                 Eigen::VectorXd::Constant(spec.action_dim, action_max));
  return Policy(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), spec.seed));
}

/// SmallUntrainedPolicy of the default spec (A=2, H=16, O=3, To=2) with `scheduler` and
/// network seed `seed`.
inline Policy SmallUntrainedPolicy(const std::string& scheduler, uint64_t seed) {
  SmallPolicySpec spec;
  spec.scheduler = scheduler;
  spec.seed = seed;
  return SmallUntrainedPolicy(spec);
}

/// An observation history (O=3 x To=2) of the default spec, varying with `v`.
inline Eigen::MatrixXd SmallObsHistory(double v) {
  Eigen::MatrixXd o(3, 2);
  o << v, 0.5 * v, -0.2, 0.1, v, 0.3;
  return o;
}

/// The untrained policy the service tests serve: the default spec with H=8, h=4, a
/// 16-wide network and seed 5 (A=2, O=3, To=2).
inline Policy ServedTestPolicy() {
  SmallPolicySpec spec;
  spec.horizon = 8;
  spec.action_horizon = 4;
  spec.hidden_dim = 16;
  spec.seed = 5;
  return SmallUntrainedPolicy(spec);
}

/// Trains `pc` for tc.num_steps steps (cosine LR with warm-up) on batches of `batch`
/// flattened chunks drawn by `draw(batch, rng)` with all-zero observations, and returns it
/// with its EMA weights and the given normalizers. Deterministic for fixed seeds.
inline Policy TrainOnDraws(const PolicyConfig& pc, const TrainConfig& tc, int batch,
                           const std::function<Matrix(int, Rng&)>& draw,
                           const Normalizer& obs_normalizer, const Normalizer& action_normalizer) {
  Learner learner(pc, tc);
  Rng data_rng(2), noise_rng(3);
  const Matrix obs = Matrix::Zero(pc.obs_dim * pc.obs_horizon, batch);
  for (int64_t s = 0; s < tc.num_steps; ++s) {
    learner.Step(draw(batch, data_rng), obs,
                 CosineWarmupLr(tc.optimizer.lr, s, tc.warmup_steps, tc.num_steps), noise_rng);
  }
  auto net = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  net->mutable_params() = learner.ema().values();
  return Policy(pc, obs_normalizer, action_normalizer, std::move(net));
}

/// Sizes and training length of a toy policy trained on drawn data: a constant (zero)
/// one-dimensional observation, a two-block network, actions normalized from [-1, 1].
struct ToyPolicySpec {
  std::string scheduler = "ddpm";
  int horizon = 1;
  int obs_horizon = 1;
  int action_horizon = 1;
  int action_dim = 1;
  int hidden_dim = 64;
  int64_t num_steps = 2500;  ///< training steps
  int batch = 256;           ///< chunks drawn per step
};

/// A toy policy of `spec` trained by TrainOnDraws on chunks drawn by `draw` (seed 1,
/// learning rate 2e-3, 100 warm-up steps). Deterministic.
inline Policy TrainToyPolicy(const ToyPolicySpec& spec,
                             const std::function<Matrix(int, Rng&)>& draw) {
  PolicyConfig pc;
  pc.horizon = spec.horizon;
  pc.obs_horizon = spec.obs_horizon;
  pc.action_horizon = spec.action_horizon;
  pc.obs_dim = 1;
  pc.action_dim = spec.action_dim;
  pc.network.hidden_dim = spec.hidden_dim;
  pc.network.num_blocks = 2;
  pc.network.time_embed_dim = 16;
  pc.scheduler.type = spec.scheduler;
  TrainConfig tc;
  tc.seed = 1;
  tc.optimizer.lr = 2e-3;
  tc.warmup_steps = 100;
  tc.num_steps = spec.num_steps;
  const Normalizer obs_norm(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  const Normalizer act_norm(Eigen::VectorXd::Constant(spec.action_dim, -1),
                            Eigen::VectorXd::Constant(spec.action_dim, 1));
  return TrainOnDraws(pc, tc, spec.batch, draw, obs_norm, act_norm);
}

}  // namespace sgad::testing
