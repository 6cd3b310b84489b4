#pragma once

// Configuration of the diffusion policy and its training, as strict config structs
// (common/config/config.h). Defaults are the published low-dim PushT diffusion-policy
// recipe: H=16, To=2, AdamW 1e-4, cosine schedule, EMA.

#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.h"

namespace sgad {

/// The denoiser network.
struct NetworkConfig {
  /// Network family: "residual_mlp" (model/mlp_denoiser.h) or "unet1d" (the conditional
  /// 1-D temporal U-Net, model/unet_denoiser.h).
  std::string type = "residual_mlp";
  int hidden_dim = 256;               ///< residual_mlp: width of the residual stream
  int num_blocks = 3;                 ///< residual_mlp: residual blocks, each FiLM-conditioned
  int time_embed_dim = 64;            ///< sinusoidal timestep/sigma embedding size (even)
  /// unet1d: channels of each resolution level, finest first; horizon must be divisible
  /// by 2^(levels - 1).
  std::vector<int> down_dims = {64, 128, 256};
  int kernel_size = 5;                ///< unet1d: width of the convolutions (odd)
  int n_groups = 8;                   ///< unet1d: GroupNorm groups; divides every down_dims entry
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("type", type, OneOf{std::vector<std::string>{"residual_mlp", "unet1d"}});
    a.Field("hidden_dim", hidden_dim, InRange(1, 16384));
    a.Field("num_blocks", num_blocks, InRange(0, 256));
    a.Field("time_embed_dim", time_embed_dim, InRange(2, 4096));
    // The unet1d keys exist only for that type (read after "type"), so a residual_mlp
    // config serializes, and hashes, exactly as before they were added.
    if (type == "unet1d") {
      a.Field("down_dims", down_dims, InRange(1, 8192));
      a.Field("kernel_size", kernel_size, InRange(1, 63));
      a.Field("n_groups", n_groups, InRange(1, 8192));
    }
  }
};

/// Discrete-time diffusion (DDPM training; DDPM and DDIM sampling).
struct DiffusionConfig {
  int num_train_steps = 100;                     ///< T
  std::string beta_schedule = "squaredcos_cap_v2";  ///< "squaredcos_cap_v2" or "linear"
  double beta_start = 1e-4;                      ///< first beta of the linear schedule
  double beta_end = 0.02;                        ///< last beta of the linear schedule
  bool clip_sample = true;                       ///< clip predicted x0 to [-1, 1]
  int ddim_steps = 10;                           ///< K: DDIM inference steps (K <= T)
  double ddim_eta = 0.0;                         ///< DDIM stochasticity: 0 deterministic, 1 DDPM-like
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("num_train_steps", num_train_steps, InRange(2, 100000));
    a.Field("beta_schedule", beta_schedule, OneOf{std::vector<std::string>{"squaredcos_cap_v2", "linear"}});
    a.Field("beta_start", beta_start, InRange(0.0, 1.0));
    a.Field("beta_end", beta_end, InRange(0.0, 1.0));
    a.Field("clip_sample", clip_sample);
    a.Field("ddim_steps", ddim_steps, InRange(1, 100000));
    a.Field("ddim_eta", ddim_eta, InRange(0.0, 1.0));
  }
};

/// EDM (Karras et al. 2022): sigma parameterization, preconditioning, PF-ODE solvers.
struct EdmConfig {
  double sigma_min = 0.002;      ///< smallest sampling sigma (normalized action units)
  double sigma_max = 80.0;       ///< largest sampling sigma
  double sigma_data = 0.5;       ///< data standard deviation assumed by the preconditioning
  double rho = 7.0;              ///< Karras time-step exponent
  double p_mean = -1.2;          ///< training: ln(sigma) ~ N(p_mean, p_std^2)
  double p_std = 1.2;            ///< see p_mean
  int num_steps = 18;            ///< sigma levels of the sampling schedule
  std::string solver = "heun";   ///< "heun" (2nd order) or "euler"
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("sigma_min", sigma_min, AtLeast(1e-6));
    a.Field("sigma_max", sigma_max, AtLeast(1e-6));
    a.Field("sigma_data", sigma_data, AtLeast(1e-6));
    a.Field("rho", rho, AtLeast(1e-3));
    a.Field("p_mean", p_mean);
    a.Field("p_std", p_std, AtLeast(0.0));
    a.Field("num_steps", num_steps, InRange(1, 10000));
    a.Field("solver", solver, OneOf{std::vector<std::string>{"heun", "euler"}});
  }
};

/// Flow matching: linear path x_t = t*x1 + (1-t)*noise, t from 0 (noise) to 1 (data).
struct FlowConfig {
  int num_steps = 10;  ///< Euler steps of the sampling ODE
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("num_steps", num_steps, InRange(1, 10000));
  }
};

/// Which scheduler trains and samples the policy, and each one's settings.
struct SchedulerConfig {
  std::string type = "ddpm";   ///< "ddpm", "ddim", "edm" or "flow"
  DiffusionConfig diffusion;   ///< used by "ddpm" and "ddim"
  EdmConfig edm;               ///< used by "edm"
  FlowConfig flow;             ///< used by "flow"
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("type", type, OneOf{std::vector<std::string>{"ddpm", "ddim", "edm", "flow"}});
    a.Field("diffusion", diffusion);
    a.Field("edm", edm);
    a.Field("flow", flow);
  }
};

/// The policy: what it observes, what it predicts, its network and scheduler.
struct PolicyConfig {
  int obs_horizon = 2;                ///< To: observations conditioning one chunk
  int horizon = 16;                   ///< H: actions per predicted chunk
  int action_horizon = 8;             ///< h trained for (1..H-To+1); served clients send their own
  int obs_dim = 0;                    ///< O: observation size; 0 = taken from the dataset
  int action_dim = 0;                 ///< A: action size; 0 = taken from the dataset
  std::vector<std::string> obs_keys;  ///< robomimic obs/<key> datasets concatenated, in order
  /// Predict the observations with the actions: each step of a denoised trajectory is
  /// [action (A); observation (O)] and guidance acts on both. false: actions only.
  bool predict_obs = false;
  /// Condition the network on the observation history (FiLM). false (needs predict_obs):
  /// the network is unconditioned and the To observed steps are imposed on the
  /// trajectory before every evaluation (inpainting); ddpm, ddim and flow only.
  bool obs_as_global_cond = true;
  /// Actions relative to an observation: "" predicts absolute actions; an obs key (one of
  /// obs_keys, at most action_dim wide) makes the network predict every action of a chunk
  /// minus that key's value at the last observed step, subtracted from the action's
  /// leading dims (e.g. goal positions as offsets from the current effector target).
  /// Chunks are served in absolute units either way. Needs predict_obs: false.
  std::string action_reference;
  /// Where action_reference sits in one observation step: its first row and its width.
  /// -1 / 0 = taken from the dataset's keys when training (a set value must agree).
  int action_reference_row = -1;
  int action_reference_dim = 0;       ///< see action_reference_row
  NetworkConfig network;              ///< the denoiser
  SchedulerConfig scheduler;          ///< training target and sampling loop

  /// Per-step width of a denoised trajectory: A, or A + O when predict_obs.
  int step_dim() const { return action_dim + (predict_obs ? obs_dim : 0); }
  /// True when the observed steps are imposed by inpainting (!obs_as_global_cond).
  bool inpaints_obs() const { return !obs_as_global_cond; }
  /// True when actions are predicted relative to an observation (action_reference).
  bool relative_actions() const { return !action_reference.empty(); }

  template <typename Archive>
  void Visit(Archive& a) {
    // Upper bounds match the wire caps of observation_t and action_chunk_t.
    a.Field("obs_horizon", obs_horizon, InRange(1, 64));
    a.Field("horizon", horizon, InRange(1, 1024));
    a.Field("action_horizon", action_horizon, InRange(1, 1024));
    a.Field("obs_dim", obs_dim, InRange(0, 65536));
    a.Field("action_dim", action_dim, InRange(0, 1024));
    a.Field("obs_keys", obs_keys);
    a.Field("predict_obs", predict_obs);
    a.Field("obs_as_global_cond", obs_as_global_cond);
    a.Field("action_reference", action_reference);
    a.Field("action_reference_row", action_reference_row, InRange(-1, 65535));
    a.Field("action_reference_dim", action_reference_dim, InRange(0, 1024));
    a.Field("network", network);
    a.Field("scheduler", scheduler);
  }
};

/// AdamW with decoupled weight decay (PyTorch semantics).
struct OptimizerConfig {
  double lr = 1e-4;            ///< peak learning rate
  double beta1 = 0.95;         ///< first-moment decay
  double beta2 = 0.999;        ///< second-moment decay
  double eps = 1e-8;           ///< denominator guard
  double weight_decay = 1e-6;  ///< decoupled decay per step, scaled by lr
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("lr", lr, AtLeast(0.0));
    a.Field("beta1", beta1, InRange(0.0, 1.0));
    a.Field("beta2", beta2, InRange(0.0, 1.0));
    a.Field("eps", eps, AtLeast(0.0));
    a.Field("weight_decay", weight_decay, AtLeast(0.0));
  }
};

/// Exponential moving average of weights (Diffusion Policy's EMAModel).
struct EmaConfig {
  double power = 0.75;        ///< decay = 1 - (1 + step/inv_gamma)^-power
  double inv_gamma = 1.0;     ///< see power
  double min_decay = 0.0;     ///< lower clamp of the decay
  double max_decay = 0.9999;  ///< upper clamp of the decay
  int update_after_step = 0;  ///< optimizer steps before the average starts moving
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("power", power, AtLeast(0.0));
    a.Field("inv_gamma", inv_gamma, AtLeast(1e-12));
    a.Field("min_decay", min_decay, InRange(0.0, 1.0));
    a.Field("max_decay", max_decay, InRange(0.0, 1.0));
    a.Field("update_after_step", update_after_step, AtLeast(0));
  }
};

/// The training loop.
struct TrainConfig {
  int64_t num_steps = 20000;       ///< optimizer steps in total
  int batch_size = 256;            ///< windows per step
  int64_t warmup_steps = 500;      ///< linear LR warm-up, then cosine decay to 0
  int64_t seed = 0;                ///< seeds initialization, shuffling, noise and the split
  double val_ratio = 0.02;         ///< share of episodes held out (at least one if > 0)
  int64_t val_every = 1000;        ///< steps between validation losses; 0 = never
  int val_batches = 4;             ///< batches averaged per validation loss
  int64_t checkpoint_every = 5000; ///< steps between checkpoints; 0 = only at the end
  int num_shards = 2;              ///< batch shards computed in parallel (fixed: determinism)
  /// Smallest range of an observation dimension's normalizer limits, data units: a
  /// non-constant dimension narrower than this in the training data has its limits
  /// widened about their midpoint to this (0: the fitted limits, Diffusion Policy's).
  double obs_min_range = 0.0;
  OptimizerConfig optimizer;       ///< AdamW
  EmaConfig ema;                   ///< EMA of weights
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("num_steps", num_steps, InRange<int64_t>(1, int64_t{1} << 40));
    a.Field("batch_size", batch_size, InRange(1, 1 << 20));
    a.Field("warmup_steps", warmup_steps, AtLeast<int64_t>(0));
    a.Field("seed", seed);
    a.Field("val_ratio", val_ratio, InRange(0.0, 0.9));
    a.Field("val_every", val_every, AtLeast<int64_t>(0));
    a.Field("val_batches", val_batches, InRange(1, 1 << 20));
    a.Field("checkpoint_every", checkpoint_every, AtLeast<int64_t>(0));
    a.Field("num_shards", num_shards, InRange(1, 1024));
    a.Field("obs_min_range", obs_min_range, InRange(0.0, 1e6));
    a.Field("optimizer", optimizer);
    a.Field("ema", ema);
  }
};

/// Everything sgad-train needs: the policy and how to train it. This is the "full
/// effective config" stored in checkpoints.
struct TrainingRunConfig {
  PolicyConfig policy;  ///< the model
  TrainConfig train;    ///< the optimization
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("policy", policy);
    a.Field("train", train);
  }
};

/// Checks relations between fields that bounds cannot express (e.g. h <= H-To+1,
/// DDIM steps <= T, EDM sigma_min < sigma_max, even embedding size), after
/// ValidateConfig. Throws ConfigError naming the key.
void CheckPolicyConfig(const PolicyConfig& config);

/// What a policy of `config` would take in memory, estimated before anything is allocated.
struct MemoryEstimate {
  double parameters = 0;  ///< network parameters
  double bytes = 0;       ///< bytes: the network (serving), or with optimizer state and a
                          ///< batch of activations (training)
};

/// Estimates the memory of serving (batch 0: weights and their average, as a checkpoint
/// loads them) or training with `batch` windows per step (weights, gradients, Adam's two
/// moments, the average, and the batch's activations). Uses config.obs_dim and
/// action_dim as given (0 contributes nothing). Thread-safe.
MemoryEstimate EstimateMemory(const PolicyConfig& config, int64_t batch = 0);

/// Throws ConfigError, naming `what`, the estimate and the limit, if EstimateMemory exceeds
/// `limit_bytes` (0: this machine's physical memory). Thread-safe.
void CheckFitsInMemory(const PolicyConfig& config, int64_t batch, const std::string& what,
                       double limit_bytes = 0);

}  // namespace sgad
