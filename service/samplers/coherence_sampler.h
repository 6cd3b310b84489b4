#pragma once

// Coherence sampling: N samples, the one nearest the prior on the overlap is executed.

#include "service/samplers/registry.h"

namespace sgad {

/// Settings of coherence sampling. Thread-safe to read.
struct CoherenceSettings {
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

/// The registry entry of this sampler.
SamplerInfo CoherenceSamplerInfo();

}  // namespace sgad
