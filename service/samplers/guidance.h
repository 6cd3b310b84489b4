#pragma once

// Self-GAD guidance (paper section III): at every guided denoising
// step, pull each sample toward its client's prior on the overlap with the loss
//
//   L(x) = sum_{k=To-1}^{H-1-h} w_k * ||x_k - prior_{k+h}||^2,  w_k = decay^(k-(To-1))
//
// (or the unsquared norm of the reference code), in the policy's normalized space. The
// gradient is analytic; no network backward pass is involved.
//
// Two forms are offered (GuidanceSettings::guidance_form):
//  - "reference": the reference code's explicit update, eps <- eps + beta * dL/dx_t at the
//    current sample x_t (DDPM, DDIM); for EDM the same in eps terms,
//    D <- D - (sigma) * beta * dL/dx at the variance-preserving point x/sqrt(1+sigma^2);
//    for flow matching a <- a - beta * dL/da after each Euler step.
//  - "proximal" (default): an implicit step on the denoised estimate x0_hat,
//    x0 <- argmin_y 1/2 ||y - x0_hat||^2 + lambda * L(y), lambda = beta * noise/signal,
//    converted back to the scheduler's prediction. To first order in beta this is the
//    reference update with the gradient taken at x0_hat instead of x_t (the eps update
//    moves x0_hat by -(noise/signal) * beta * dL); unlike it, it is stable for any beta,
//    converges to the prior as beta grows, and never leaves the clip range of DDPM's x0.
//
// Both differ from the reference code in two deliberate ways: beta is per sample (the
// reference divides its loss by the evaluation batch, so its beta ~ 4000 is ~ 40 here with
// 101 parallel environments), and the prior is shifted by h (the reference shifts by h+1,
// an off-by-one).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/parameters.h"
#include "service/samplers/overlap.h"
#include "common/config/config.h"
#include "model/scheduler.h"

namespace sgad {

/// The settings of Self-GAD guidance (config keys of server.sampler). Thread-safe to read.
struct GuidanceSettings {
  /// Guidance scale, per sample (not divided by the batch, unlike the reference code: its
  /// beta_ref = beta * evaluation batch size, e.g. 4000 ~ 40 with 101 envs).
  double beta = 40.0;
  /// Weight decay per overlap index: w_k = decay^(k - (To-1)).
  double guidance_decay = 0.5;
  /// Square the per-step norm of the loss (the paper); false: the reference code's
  /// unsquared norm.
  bool squared_norm = true;
  /// "proximal" (default): an implicit step on the denoised estimate, stable for any beta
  /// and equal to the reference to first order; "reference": the explicit update of the
  /// reference code (eps += beta * dL/dx_t; for flow matching a -= beta * dL/da).
  std::string guidance_form = "proximal";
  /// Guided part of the denoising schedule, as fractions of its steps: steps with
  /// start <= step/num_steps < end are guided. Default: all.
  double guidance_start = 0.0;
  double guidance_end = 1.0;  ///< see guidance_start

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("beta", beta, AtLeast(0.0));
    a.Field("guidance_decay", guidance_decay, InRange(0.0, 1.0));
    a.Field("squared_norm", squared_norm);
    a.Field("guidance_form", guidance_form, OneOf({"proximal", "reference"}));
    a.Field("guidance_start", guidance_start, InRange(0.0, 1.0));
    a.Field("guidance_end", guidance_end, InRange(0.0, 1.0));
  }
};

/// What one sample (column) is guided toward.
struct GuidanceTarget {
  bool active = false;    ///< false: no prior yet (first decision), no guidance
  ChunkOverlap overlap;   ///< alignment with the prior
  Eigen::VectorXf prior;  ///< the prior chunk, normalized and flattened (A*H), unshifted
};

/// The Self-GAD step hook for one batched sampling run. Not thread-safe; make one per
/// run. Columns of the sampled batch map one-to-one to `targets`.
class SelfGuidance final : public StepHook {
 public:
  /// `config` supplies beta, decay, the norm, the form and the guided steps.
  SelfGuidance(const GuidanceSettings& config, int action_dim, std::vector<GuidanceTarget> targets);

  void OnPrediction(StepContext& ctx) override;
  void OnStepEnd(StepContext& ctx) override;

  /// L of a flattened normalized chunk `x` against the target of `column` (0 if inactive).
  double Loss(const Eigen::Ref<const Eigen::VectorXf>& x, int column) const;

  /// Guided model evaluations so far, for diagnostics.
  int guided_evaluations() const { return guided_evaluations_; }

 private:
  bool Guided(const StepContext& ctx) const;
  /// x <- x - scale * dL/dx on the overlap of `column` (explicit gradient step).
  void GradientStep(Eigen::Ref<Eigen::VectorXf> x, int column, double scale,
                    const Eigen::VectorXf* at) const;
  /// x <- prox_{lambda L}(x) on the overlap of `column`; lambda = infinity snaps to the prior.
  void ProximalStep(Eigen::Ref<Eigen::VectorXf> x, int column, double lambda) const;

  double beta_;
  bool squared_;
  bool proximal_;
  double start_, end_;
  int action_dim_;
  std::vector<GuidanceTarget> targets_;
  std::vector<Eigen::VectorXd> weights_;  // per column, over its overlap
  int guided_evaluations_ = 0;
};

}  // namespace sgad
