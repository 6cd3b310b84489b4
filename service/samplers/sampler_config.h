#pragma once

// Settings of the inference-time samplers (issue 4; DESIGN.md section 2), as a strict
// config struct (common/config/config.h).

#include <string>

#include "common/config/config.h"

namespace sgad {

/// Which sampler chooses the executed chunk, and its settings. Thread-safe to read.
struct SamplerConfig {
  /// random | ema | coherence | contrast | bid | warmstart | selfgad
  std::string name = "random";
  /// N: candidates drawn per decision (of each policy, for contrast and bid).
  int num_samples = 1;

  /// Self-GAD guidance scale, per sample (not divided by the batch, unlike the reference
  /// code: its beta_ref = beta * evaluation batch size, e.g. 4000 ~ 40 with 101 envs).
  double beta = 40.0;
  /// Self-GAD weight decay per overlap index: w_k = decay^(k - (To-1)).
  double guidance_decay = 0.5;
  /// Square the per-step norm of the Self-GAD loss (the paper); false: the reference
  /// code's unsquared norm.
  bool squared_norm = true;
  /// "proximal" (default): an implicit step on the denoised estimate, stable for any beta
  /// and equal to the reference to first order; "reference": the explicit update of the
  /// reference code (eps += beta * dL/dx_t; for flow matching a -= beta * dL/da).
  std::string guidance_form = "proximal";
  /// Guided part of the denoising schedule, as fractions of its steps: steps with
  /// start <= step/num_steps < end are guided. Default: all.
  double guidance_start = 0.0;
  double guidance_end = 1.0;  ///< see guidance_start

  /// Temporal ensembling weight of the prior: pred = lambda*prior + (1-lambda)*pred.
  double ema_lambda = 0.5;
  /// Coherence weight decay: w_j = decay^j / sum_i decay^i over the overlap.
  double coherence_decay = 0.5;
  /// BID and contrast: candidates are grouped in modes of N / num_modes.
  int num_modes = 3;
  /// Warm start: fraction of the schedule re-run from the noised, shifted prior (1: all).
  double warmstart_strength = 0.5;

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("name", name,
            OneOf({"random", "ema", "coherence", "contrast", "bid", "warmstart", "selfgad"}));
    a.Field("num_samples", num_samples, InRange(1, 1024));
    a.Field("beta", beta, AtLeast(0.0));
    a.Field("guidance_decay", guidance_decay, InRange(0.0, 1.0));
    a.Field("squared_norm", squared_norm);
    a.Field("guidance_form", guidance_form, OneOf({"proximal", "reference"}));
    a.Field("guidance_start", guidance_start, InRange(0.0, 1.0));
    a.Field("guidance_end", guidance_end, InRange(0.0, 1.0));
    a.Field("ema_lambda", ema_lambda, InRange(0.0, 1.0));
    a.Field("coherence_decay", coherence_decay, InRange(0.0, 1.0));
    a.Field("num_modes", num_modes, AtLeast(1));
    a.Field("warmstart_strength", warmstart_strength, InRange(0.0, 1.0));
  }
};

}  // namespace sgad
