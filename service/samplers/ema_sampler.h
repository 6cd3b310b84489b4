#pragma once

// Temporal ensembling: one sample per decision, blended with the shifted prior.

#include "service/samplers/registry.h"

namespace sgad {

/// Settings of temporal ensembling. Thread-safe to read.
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

/// The registry entry of this sampler.
SamplerInfo EmaSamplerInfo();

}  // namespace sgad
