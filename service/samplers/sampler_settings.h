#pragma once

// The settings struct of every registered sampler, and the pieces several of them share.
// Each struct has Visit(Archive&) listing its keys (flat under server.sampler) and a
// Report() of what the sampler states in every chunk; SamplerConfig::settings<T>() gives
// access to the named sampler's. Plain values: not thread-safe to modify, const access is
// thread-safe.

#include "service/samplers/guidance.h"
#include "service/samplers/sampler.h"

namespace sgad {

/// Settings of a sampler without any: it reads no key and reports nothing.
struct NoSettings {
  /// Lists the fields for config loading (none).
  template <typename Archive>
  void Visit(Archive&) {}
  /// Reports nothing.
  SamplerReport Report() const { return {}; }
};

/// The coherence decay of samplers that weigh candidates' prior distances by it.
struct CoherenceDecaySetting {
  /// Coherence weight decay: w_j = decay^j / sum_i decay^i over the overlap.
  double coherence_decay = kDefaultCoherenceDecay;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("coherence_decay", coherence_decay, InRange(0.0, 1.0));
  }
  /// Reports the coherence decay.
  SamplerReport Report() const {
    SamplerReport r;
    r.decay = coherence_decay;
    return r;
  }
};

/// The coherence decay and the mode count of samplers that compare strong candidates with
/// weak ones in groups of N / num_modes.
struct ModeSettings : CoherenceDecaySetting {
  /// Candidates are grouped in modes of N / num_modes (contrast: compared with the
  /// nearest N / num_modes of each policy).
  int num_modes = 3;
  /// Lists the fields for config loading: the coherence decay, then num_modes.
  template <typename Archive>
  void Visit(Archive& a) {
    CoherenceDecaySetting::Visit(a);
    a.Field("num_modes", num_modes, InRange(1, 1024));
  }
};

/// Settings of the random sampler: none, it executes one fresh sample per decision.
struct RandomSettings : NoSettings {};

/// Settings of temporal ensembling.
struct EmaSettings {
  /// Weight of the prior on the overlap: pred = lambda*prior + (1-lambda)*pred.
  double ema_lambda = 0.5;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("ema_lambda", ema_lambda, InRange(0.0, 1.0));
  }
  /// Reports ema_lambda.
  SamplerReport Report() const {
    SamplerReport r;
    r.ema_lambda = ema_lambda;
    return r;
  }
};

/// Settings of coherence sampling: its coherence decay.
struct CoherenceSettings : CoherenceDecaySetting {};

/// Settings of contrastive selection: the decay of the candidates' reported prior
/// distances, and its mode count.
struct ContrastSettings : ModeSettings {};

/// Settings of bidirectional decoding: the coherence decay of its backward criterion, and
/// its mode count.
struct BidSettings : ModeSettings {};

/// Settings of `bid_fork`, the variant of BID the paper's reference code runs: the
/// coherence decay and its `factor` (candidates kept by coherence; contrast over the
/// nearest N / factor of each policy).
struct BidForkSettings : CoherenceDecaySetting {
  /// Strong candidates kept by coherence with the prior; the contrast compares each with
  /// its nearest N / factor - 1 other strong candidates and N / factor weak ones.
  int factor = 3;
  /// Lists the fields for config loading: the coherence decay, then factor.
  template <typename Archive>
  void Visit(Archive& a) {
    CoherenceDecaySetting::Visit(a);
    a.Field("factor", factor, InRange(1, 1024));
  }
};

/// Settings of warm starting. It reports nothing (NoSettings::Report): the strength is
/// not part of the chunk message.
struct WarmstartSettings : NoSettings {
  /// Fraction of the schedule re-run from the noised, shifted prior (1: all).
  double warmstart_strength = 0.5;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("warmstart_strength", warmstart_strength, InRange(0.0, 1.0));
  }
};

/// Settings of Self-GAD (sampler `selfgad`, the paper's operator): its guidance with the
/// reference code's defaults, and the coherence decay that chooses among N > 1 guided
/// samples.
struct SelfGadSettings : GuidanceSettings, CoherenceDecaySetting {
  /// Delay awareness for real-time execution: the first d executed actions of each new
  /// chunk (d the client's measured delay) are frozen to the prior's aligned actions, in
  /// the denoised estimate at every step and exactly in the result; the guidance keeps
  /// its own weights and beta. false: d is ignored (every result as without it).
  bool delay_aware = false;
  /// Lists the fields for config loading: the guidance's, the coherence decay, then
  /// delay_aware.
  template <typename Archive>
  void Visit(Archive& a) {
    GuidanceSettings::Visit(a);
    CoherenceDecaySetting::Visit(a);
    a.Field("delay_aware", delay_aware);
  }
  /// Reports beta (as configured, on its beta_scale) and the guidance decay.
  SamplerReport Report() const {
    SamplerReport r;
    r.beta = beta;
    r.decay = guidance_decay;
    return r;
  }
};

/// Settings of `rtc`, Real-Time Chunking's guidance (service/samplers/realtime.h): the
/// largest guidance weight, the prefix schedule, and the coherence decay that chooses
/// among N > 1 guided samples.
struct RtcSettings : CoherenceDecaySetting {
  /// The largest guidance weight (the reference's max_guidance_weight), unitless.
  double beta = 5.0;
  /// RTC's prefix schedule of the soft weights: "exp" (published), "linear", "ones", "zeros".
  std::string prefix_schedule = "exp";
  /// Lists the fields for config loading: beta, the schedule, then the coherence decay.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("beta", beta, AtLeast(0.0));
    a.Field("prefix_schedule", prefix_schedule, OneOf({"exp", "linear", "ones", "zeros"}));
    CoherenceDecaySetting::Visit(a);
  }
  /// Reports beta (the largest guidance weight); decay 0 (no geometric decay).
  SamplerReport Report() const {
    SamplerReport r;
    r.beta = beta;
    return r;
  }
};

/// The defaults of `selfgad_proximal`, this project's own operator (settings type
/// SelfGadSettings, the same keys): proximal form, squared norm, per-sample beta 40,
/// aligned overlap, start from noise.
inline SelfGadSettings SelfGadProximalDefaults() {
  SelfGadSettings s;
  s.beta = 40.0;
  s.beta_scale = "per_sample";
  s.squared_norm = true;
  s.guidance_form = "proximal";
  s.guidance_overlap = "aligned";
  s.guidance_init = "noise";
  return s;
}

}  // namespace sgad
