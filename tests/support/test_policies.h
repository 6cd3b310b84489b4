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
  int steps = 10;  ///< DDIM, EDM and flow-matching steps
  uint64_t seed = 3;
  std::vector<std::string> obs_keys;  ///< named observation keys (sizes summing to obs_dim)
};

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
  c.scheduler.diffusion.ddim_steps = spec.steps;
  c.scheduler.edm.num_steps = spec.steps;
  c.scheduler.flow.num_steps = spec.steps;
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

}  // namespace sgad::testing
