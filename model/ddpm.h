#pragma once

// Discrete-time diffusion (Ho et al. 2020) with epsilon prediction: DDPM ancestral
// sampling with the fixed_small variance, and DDIM (Song et al. 2021) with K steps.
// Both follow diffusers' DDPMScheduler / DDIMScheduler as Diffusion Policy configures
// them (clip_sample, set_alpha_to_one, steps_offset 0, "leading" DDIM spacing).

#include <vector>

#include "model/scheduler.h"

namespace sgad {

/// The beta schedule of T training steps and its cumulative products (double precision).
struct NoiseSchedule {
  std::vector<double> betas;       ///< beta_t, t = 0..T-1
  std::vector<double> alpha_bars;  ///< prod_{s<=t} (1 - beta_s)

  /// The schedule for `config` ("squaredcos_cap_v2": Nichol & Dhariwal's cosine
  /// alpha-bar with betas capped at 0.999; "linear": beta_start..beta_end).
  static NoiseSchedule Make(const DiffusionConfig& config);
  /// alpha_bar at t, with alpha_bar(-1) = 1 (set_alpha_to_one).
  double AlphaBar(int t) const { return t < 0 ? 1.0 : alpha_bars.at(static_cast<size_t>(t)); }
  /// T.
  int size() const { return static_cast<int>(betas.size()); }
};

/// Shared training target (epsilon) and sampling loop of DDPM and DDIM. Each step maps
/// (x_t, predicted x0) to x_prev = c_x0 * x0 + c_xt * x_t + std * z; subclasses give
/// the timesteps and the coefficients.
class DiscreteDiffusionScheduler : public Scheduler {
 public:
  Prediction prediction() const override { return Prediction::kEpsilon; }
  int num_steps() const override { return static_cast<int>(timesteps_.size()); }
  void MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const override;
  Matrix Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                const SampleOptions& options = {}, StepHook* hook = nullptr) const override;

  /// The training noise schedule.
  const NoiseSchedule& schedule() const { return schedule_; }
  /// The sampling timesteps, descending.
  const std::vector<int>& timesteps() const { return timesteps_; }

  /// Coefficients of one update from timestep t to t_prev (t_prev = -1 at the end).
  struct Coefficients {
    double x0 = 0;   ///< weight of the (clipped) predicted x0
    double xt = 0;   ///< weight of the current sample
    double std = 0;  ///< standard deviation of the added noise (0: no draw)
  };
  /// See Coefficients.
  virtual Coefficients StepCoefficients(int t, int t_prev) const = 0;

 protected:
  DiscreteDiffusionScheduler(const DiffusionConfig& config, std::vector<int> timesteps);
  DiffusionConfig config_;
  NoiseSchedule schedule_;
  std::vector<int> timesteps_;
};

/// DDPM: all T steps, posterior mean from the clipped x0, fixed_small variance
/// beta_tilde_t = (1 - abar_{t-1}) / (1 - abar_t) * beta_t (no noise at t = 0).
class DdpmScheduler final : public DiscreteDiffusionScheduler {
 public:
  /// Uses config.num_train_steps, beta schedule and clip_sample.
  explicit DdpmScheduler(const DiffusionConfig& config);
  std::string name() const override { return "ddpm"; }
  Coefficients StepCoefficients(int t, int t_prev) const override;
};

/// DDIM: K = config.ddim_steps steps at t = (K-1-i) * (T / K), eta = config.ddim_eta;
/// the update uses the epsilon implied by the clipped x0 (use_clipped_model_output).
class DdimScheduler final : public DiscreteDiffusionScheduler {
 public:
  /// Uses config.ddim_steps and ddim_eta besides the training schedule.
  explicit DdimScheduler(const DiffusionConfig& config);
  std::string name() const override { return "ddim"; }
  Coefficients StepCoefficients(int t, int t_prev) const override;
};

}  // namespace sgad
