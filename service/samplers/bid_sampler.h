#pragma once

// Bidirectional decoding (BID): N samples of a strong and of a weak policy, filtered by
// coherence with the prior (backward), then chosen by contrast (forward).

#include "service/samplers/registry.h"

namespace sgad {

/// Settings of bidirectional decoding. Thread-safe to read.
struct BidSettings {
  /// Coherence weight decay of the backward criterion (as CoherenceSettings).
  double coherence_decay = kDefaultCoherenceDecay;
  /// Candidates are grouped in modes of N / num_modes.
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
SamplerInfo BidSamplerInfo();

}  // namespace sgad
