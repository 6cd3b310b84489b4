#pragma once

// Contrastive selection: N samples of a strong and of a weak policy; the strong sample
// closest to its peers and farthest from the weak ones is executed.

#include "service/samplers/registry.h"

namespace sgad {

/// Settings of contrastive selection. Thread-safe to read.
struct ContrastSettings {
  /// Decay of the candidates' reported prior distances (as CoherenceSettings).
  double coherence_decay = kDefaultCoherenceDecay;
  /// Candidates are compared with the nearest N / num_modes of each policy.
  int num_modes = 3;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("coherence_decay", coherence_decay, InRange(0.0, 1.0));
    a.Field("num_modes", num_modes, AtLeast(1));
  }
  /// Reports the coherence decay.
  SamplerReport Report() const {
    SamplerReport r;
    r.decay = coherence_decay;
    return r;
  }
};

/// The registry entry of this sampler.
SamplerInfo ContrastSamplerInfo();

}  // namespace sgad
