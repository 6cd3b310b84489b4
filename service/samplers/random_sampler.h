#pragma once

// The random sampler: one sample per decision, executed as drawn (no coherence).

#include "service/samplers/registry.h"

namespace sgad {

/// The random sampler has no settings: it executes one fresh sample per decision.
struct RandomSettings {
  /// Lists the fields for config loading (none).
  template <typename Archive>
  void Visit(Archive&) {}
  /// Reports nothing.
  SamplerReport Report() const { return {}; }
};

/// The registry entry of this sampler.
SamplerInfo RandomSamplerInfo();

}  // namespace sgad
