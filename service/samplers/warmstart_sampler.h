#pragma once

// Warm start: one sample per decision, denoised from the noised, shifted prior.

#include "service/samplers/registry.h"

namespace sgad {

/// Settings of warm starting. Thread-safe to read.
struct WarmstartSettings {
  /// Fraction of the schedule re-run from the noised, shifted prior (1: all).
  double warmstart_strength = 0.5;
  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("warmstart_strength", warmstart_strength, InRange(0.0, 1.0));
  }
  /// Reports nothing (the strength is not part of the chunk message).
  SamplerReport Report() const { return {}; }
};

/// The registry entry of this sampler.
SamplerInfo WarmstartSamplerInfo();

}  // namespace sgad
