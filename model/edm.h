#pragma once

// EDM (Karras et al. 2022, "Elucidating the Design Space of Diffusion-Based Generative
// Models"): the sigma parameterization x = x0 + sigma * eps, the preconditioned
// denoiser D(x; sigma) = c_skip x + c_out F(c_in x; c_noise), and the deterministic
// probability-flow ODE dx/dsigma = (x - D(x; sigma)) / sigma solved by Euler or Heun
// steps on the Karras sigma schedule. This is the formulation of the paper's section III.

#include <vector>

#include "model/scheduler.h"

namespace sgad {

/// EDM training (ln sigma ~ N(p_mean, p_std^2), loss weight lambda(sigma) c_out^2 = 1)
/// and PF-ODE sampling. The network F sees c_in x and level = 25 ln(sigma)
/// (i.e. 100 * c_noise with c_noise = ln(sigma) / 4).
class EdmScheduler final : public Scheduler {
 public:
  /// Uses every field of `config`.
  explicit EdmScheduler(const EdmConfig& config);

  std::string name() const override { return "edm"; }
  Prediction prediction() const override { return Prediction::kSample; }
  int num_steps() const override { return config_.num_steps; }
  int evaluations() const override;
  void MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const override;
  Matrix Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                const SampleOptions& options = {}, StepHook* hook = nullptr) const override;

  /// Karras sigmas sigma_0 > ... > sigma_{N-1} followed by sigma_N = 0.
  const std::vector<double>& sigmas() const { return sigmas_; }

  /// Preconditioning coefficients at sigma.
  struct Preconditioning {
    double c_skip, c_out, c_in, level;
  };
  /// See Preconditioning.
  Preconditioning Precondition(double sigma) const;

 private:
  /// D(x; sigma) = c_skip x + c_out F(c_in x, level).
  void Denoise(const ModelFn& model, const Matrix& x, double sigma, Matrix* denoised) const;

  EdmConfig config_;
  std::vector<double> sigmas_;
};

}  // namespace sgad
