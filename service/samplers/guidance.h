#pragma once

// Self-GAD guidance (paper section III): at every guided denoising step, pull each sample
// toward its client's prior on the overlap with the loss
//
//   L(x) = sum_k w_j * ||x_k - target_k||^p,   w_j = decay^j (j = k - first overlap index)
//
// in the policy's normalized space, with p = 1 (the reference code's unsquared norm, the
// default) or p = 2 (the paper's equation). The gradient is analytic; no network backward
// pass is involved. Every choice is a setting (GuidanceSettings); the defaults of sampler
// `selfgad` reproduce the reference code, those of `selfgad_proximal` are this project's
// own operator.
//
//  - guidance_form "reference": the explicit update eps <- eps + scale * dL/dx_t at the
//    current sample (DDPM, DDIM); for EDM the same in eps terms, D <- D - (sigma) * scale *
//    dL/dx at the variance-preserving point x/sqrt(1+sigma^2); for flow matching an exact
//    proximal step of size dt * scale on the integrated sample after each Euler step,
//    a <- prox_{dt scale L}(a + dt v), stable for any scale and a no-op at scale 0.
//  - guidance_form "proximal": an implicit step on the denoised estimate x0_hat,
//    x0 <- argmin_y 1/2 ||y - x0_hat||^2 + lambda * L(y), lambda = scale * noise/signal,
//    converted back to the scheduler's prediction.
//  - beta_scale "reference": beta is G as the reference writes it; the per-sample scale is
//    G / (reference_batch * S) with S the sum of the weights over the overlap in use (the
//    reference normalizes its weights and averages its loss over the whole evaluation
//    batch, B environments x N samples). beta_scale "per_sample": the scale is beta.
//  - guidance_overlap "aligned": new index k (from To-1 to H-1-h) is compared with prior
//    index k+h. "reference": new index k from 0 to H-3 with prior index min(k+h+1, H-1),
//    whatever h (the reference's one-step lead, its padding with the last action).
//  - guidance_init "prior": guided sampling starts from the shifted prior itself as the
//    fully noisy sample (the reference's `trajectory = prior`); "noise": from noise.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/parameters.h"
#include "service/samplers/overlap.h"
#include "common/config/config.h"
#include "model/scheduler.h"

namespace sgad {

/// The settings of Self-GAD guidance (config keys of server.sampler). Defaults are the
/// reference code's (sampler `selfgad`). Thread-safe to read.
struct GuidanceSettings {
  /// Guidance scale. With beta_scale "reference" it is the reference's G (per-sample scale
  /// G / (reference_batch * S)); with "per_sample" it is the per-sample scale itself.
  double beta = 4000.0;
  /// "reference": beta is the reference's G; "per_sample": beta is the per-sample scale.
  std::string beta_scale = "reference";
  /// With beta_scale "reference": the reference's evaluation batch B*N the loss is
  /// averaged over (101 environments x N samples per decision).
  int reference_batch = 101;
  /// Weight decay per overlap index: w_j = decay^j.
  double guidance_decay = 0.5;
  /// Square the per-step norm of the loss (the paper's equation); false: the reference
  /// code's unsquared norm.
  bool squared_norm = false;
  /// "reference": the reference's explicit update (eps += scale * dL/dx_t; for flow
  /// matching an exact proximal step of dt * scale after each Euler step); "proximal": an
  /// implicit step on the denoised estimate (this project's variant).
  std::string guidance_form = "reference";
  /// "reference": new indices 0..H-3 against prior indices k+h+1 (clamped to H-1);
  /// "aligned": new indices To-1..H-1-h against prior indices k+h.
  std::string guidance_overlap = "reference";
  /// "prior": guided samples with a prior start from the shifted prior as the fully noisy
  /// sample; "noise": from Gaussian noise.
  std::string guidance_init = "prior";
  /// Guided part of the denoising schedule, as fractions of its steps: steps with
  /// start <= step/num_steps < end are guided. Default: all.
  double guidance_start = 0.0;
  double guidance_end = 1.0;  ///< see guidance_start
  /// "fixed": beta for every decision. The adaptive rules scale it per client by a factor
  /// f, 1 at episode start, clamped to [beta_factor_min, beta_factor_max], and updated
  /// after each decision for the next one (BetaRuleState, NextBetaState):
  ///  - "consistency": a multiplicative controller toward the prior distance
  ///    `consistency_target`: f <- f * exp(consistency_gain * (d / target - 1)), d the
  ///    executed chunk's distance to its prior (task units, the coherence distance chunks
  ///    report).
  ///  - "motion": f = exp(motion_gain * m), m a running median of the exogenous motion:
  ///    with c the median over observation dims of |o_t - o_{t-1}| (task units per control
  ///    step), m <- m + clamp(c - m, -motion_step, motion_step), 0 at episode start (a
  ///    sign-like step toward c, which settles at c's median over time). The median over
  ///    dims ignores the few dims the action drives (the agent) and is 0 whenever the rest
  ///    of the world stands still, so m tracks how fast the world moves on its own.
  ///  - "motion_mean": the same with m an exponential mean of c,
  ///    m <- (1 - motion_smoothing) m + motion_smoothing c.
  std::string beta_rule = "fixed";
  /// The prior distance (task units) the consistency rule aims for.
  double consistency_target = 1.0;
  /// Step of the consistency rule's controller (log of f per unit of relative error).
  double consistency_gain = 0.5;
  double beta_factor_min = 1.0 / 16.0;  ///< lower bound of an adaptive rule's factor
  double beta_factor_max = 16.0;        ///< upper bound of an adaptive rule's factor
  /// The motion rules' log-factor per unit of motion (per task unit per control step):
  /// f = exp(motion_gain * m).
  double motion_gain = 1.2;
  /// The "motion" rule's largest change of its running median per decision (task units
  /// per control step, per decision).
  double motion_step = 0.05;
  /// The "motion_mean" rule's weight of the newest motion in its exponential mean, (0, 1].
  double motion_smoothing = 0.1;

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("beta", beta, AtLeast(0.0));
    a.Field("beta_scale", beta_scale, OneOf({"reference", "per_sample"}));
    a.Field("reference_batch", reference_batch, AtLeast(1));
    a.Field("guidance_decay", guidance_decay, InRange(0.0, 1.0));
    a.Field("squared_norm", squared_norm);
    a.Field("guidance_form", guidance_form, OneOf({"proximal", "reference"}));
    a.Field("guidance_overlap", guidance_overlap, OneOf({"reference", "aligned"}));
    a.Field("guidance_init", guidance_init, OneOf({"noise", "prior"}));
    a.Field("guidance_start", guidance_start, InRange(0.0, 1.0));
    a.Field("guidance_end", guidance_end, InRange(0.0, 1.0));
    a.Field("beta_rule", beta_rule, OneOf({"fixed", "consistency", "motion", "motion_mean"}));
    a.Field("consistency_target", consistency_target, InRange(1e-9, 1e9));
    a.Field("consistency_gain", consistency_gain, InRange(0.0, 10.0));
    a.Field("beta_factor_min", beta_factor_min, InRange(1e-6, 1.0));
    a.Field("beta_factor_max", beta_factor_max, InRange(1.0, 1e6));
    a.Field("motion_gain", motion_gain, InRange(0.0, 100.0));
    a.Field("motion_step", motion_step, InRange(0.0, 1e6));
    a.Field("motion_smoothing", motion_smoothing, InRange(1e-6, 1.0));
  }
};

/// What one sample (column) is guided toward.
struct GuidanceTarget {
  bool active = false;    ///< false: no prior yet (first decision), no guidance
  ChunkOverlap overlap;   ///< alignment with the prior (shift = h, steps executed since it)
  Eigen::VectorXf prior;  ///< the prior chunk, normalized and flattened (A*H), unshifted
  double beta_factor = 1.0;  ///< multiplier of the per-sample scale (adaptive beta rules)
  /// d: the client's inference delay, control steps (SamplerRequest::delay_steps); used by
  /// delay-aware samplers only (service/samplers/realtime.h).
  int delay = 0;
};

/// The compared indices of one column: new index k in [first, last] is pulled toward
/// `target` segment k (the prior shifted as guidance_overlap says). Plain value.
struct GuidanceSpan {
  int first = 0;           ///< first new-chunk index compared
  int last = -1;           ///< last new-chunk index compared (last < first: none)
  Eigen::VectorXf target;  ///< A*H: segment k holds the prior action index k is compared with
  /// True when nothing is compared.
  bool empty() const { return last < first; }
  /// Number of compared indices.
  int size() const { return empty() ? 0 : last - first + 1; }
};

/// The span of `target` (active) for action dimension `action_dim` under `overlap_mode`
/// ("aligned" or "reference"; see GuidanceSettings::guidance_overlap). Throws
/// std::invalid_argument for an unknown mode or a prior that is not A*H.
GuidanceSpan MakeGuidanceSpan(const GuidanceTarget& target, int action_dim,
                              const std::string& overlap_mode);

/// The per-sample scale of `config` for weights `weights` of one column: beta, or with
/// beta_scale "reference" beta / (reference_batch * sum(weights)). 0 for empty weights.
double PerSampleScale(const GuidanceSettings& config, const Eigen::VectorXd& weights);

/// The consistency rule's next factor (see GuidanceSettings::beta_rule) from the factor
/// `factor` and the chosen chunk's prior distance `distance`; `factor` itself under any
/// other rule. Thread-safe.
double NextBetaFactor(const GuidanceSettings& config, double factor, double distance);

/// What an adaptive beta rule remembers of one client between decisions. Plain value;
/// the default is the state at episode start.
struct BetaRuleState {
  double factor = 1.0;  ///< multiplier of the guidance scale for the next decision
  double signal = 0.0;  ///< the rule's own statistic (the motion rules' m, task units/step)
};

/// The exogenous motion of one decision's observation history `obs` (O x To, oldest
/// first, task units): the median over the O dims of |newest - the one before| (the mean
/// of the two middle values for even O); 0 for To < 2. Throws std::invalid_argument for
/// an empty or non-finite history. Thread-safe.
double ObservedMotion(const Eigen::MatrixXd& obs);

/// The rule state for the client's next decision after a decision with observation
/// history `obs` (task units) whose executed chunk has prior distance `distance` (task
/// units; only read when `has_prior`). The fixed rule returns `state` unchanged; the
/// consistency rule moves only after decisions with a prior; the motion rules after every
/// decision. Throws std::invalid_argument for a non-finite or negative distance or
/// observation change. Thread-safe.
BetaRuleState NextBetaState(const GuidanceSettings& config, const BetaRuleState& state,
                            bool has_prior, double distance, const Eigen::MatrixXd& obs);

/// The denoised estimate x0_hat of column `c` of a step's sample and prediction; false
/// (x0 untouched) where the scales do not define it (epsilon at signal 0 or noise 0,
/// velocity at noise 0).
bool DenoisedEstimate(const StepContext& ctx, Eigen::Index c, Eigen::VectorXf* x0);
/// Replaces column `c` of the step's prediction by the one whose denoised estimate is `x0`
/// at the same sample (the inverse of DenoisedEstimate).
void SetDenoisedEstimate(StepContext& ctx, Eigen::Index c, const Eigen::VectorXf& x0);

/// The Self-GAD step hook for one batched sampling run. Not thread-safe; make one per
/// run. Columns of the sampled batch map one-to-one to `targets`.
class SelfGuidance final : public StepHook {
 public:
  /// `config` supplies beta and its scale, decay, the norm, the form, the overlap and the
  /// guided steps. Throws std::invalid_argument for action_dim < 1 or a prior whose size
  /// is not a multiple of it.
  SelfGuidance(const GuidanceSettings& config, int action_dim, std::vector<GuidanceTarget> targets);

  void OnPrediction(StepContext& ctx) override;
  void OnStepEnd(StepContext& ctx) override;

  /// L of a flattened normalized chunk `x` against the target of `column` (0 if inactive).
  double Loss(const Eigen::Ref<const Eigen::VectorXf>& x, int column) const;
  /// The per-sample guidance scale of `column` (PerSampleScale; 0 if inactive).
  double Scale(int column) const { return scales_.at(static_cast<size_t>(column)); }
  /// The compared span of `column`.
  const GuidanceSpan& Span(int column) const { return spans_.at(static_cast<size_t>(column)); }

  /// Guided model evaluations so far, for diagnostics.
  int guided_evaluations() const { return guided_evaluations_; }

 private:
  bool Guided(const StepContext& ctx) const;
  bool Active(size_t column) const;
  /// x <- x - scale * dL/dx on the span of `column` (explicit gradient step), the gradient
  /// taken at `at` (or at x when null).
  void GradientStep(Eigen::Ref<Eigen::VectorXf> x, int column, double scale,
                    const Eigen::VectorXf* at) const;
  /// x <- prox_{lambda L}(x) on the span of `column`; lambda = infinity snaps to the prior.
  void ProximalStep(Eigen::Ref<Eigen::VectorXf> x, int column, double lambda) const;

  double beta_;
  bool squared_;
  bool proximal_;
  double start_, end_;
  int action_dim_;
  std::vector<GuidanceTarget> targets_;
  std::vector<GuidanceSpan> spans_;       // per column
  std::vector<Eigen::VectorXd> weights_;  // per column, over its span
  std::vector<double> scales_;            // per column: the per-sample scale
  int guided_evaluations_ = 0;
};

}  // namespace sgad
