#pragma once

// Self-GAD: N samples guided toward the prior at every denoising step; with N > 1 the
// one nearest the prior is executed.

#include "service/samplers/registry.h"
#include "service/samplers/guidance.h"

namespace sgad {

/// Settings of Self-GAD: its guidance, and the coherence decay that chooses among N > 1
/// guided samples. Thread-safe to read.
struct SelfGadSettings : GuidanceSettings {
  /// Coherence weight decay of the choice among N > 1 samples (as CoherenceSettings).
  double coherence_decay = kDefaultCoherenceDecay;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    GuidanceSettings::Visit(a);
    a.Field("coherence_decay", coherence_decay, InRange(0.0, 1.0));
  }
  /// Reports beta and the guidance decay.
  SamplerReport Report() const {
    SamplerReport r;
    r.beta = beta;
    r.decay = guidance_decay;
    return r;
  }
};

/// The registry entry of this sampler.
SamplerInfo SelfGadSamplerInfo();

}  // namespace sgad
