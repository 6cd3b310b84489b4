#pragma once

// Exponential moving average of the weights (Diffusion Policy's EMAModel).

#include <cstdint>

#include "model/parameters.h"
#include "model/policy_config.h"

namespace sgad {

/// EMA of a flat parameter vector: ema = decay*ema + (1-decay)*params with
/// decay(n) = clamp(1 - (1 + s/inv_gamma)^-power, min, max), s = n - update_after_step - 1,
/// and decay 0 while s <= 0 (so the first updates copy the weights). Not thread-safe.
class Ema {
 public:
  /// Starts the average at `initial`.
  Ema(const EmaConfig& config, const Vector& initial) : config_(config), values_(initial) {}

  /// The decay used by the update that follows `updates_done` earlier updates.
  double Decay(int64_t updates_done) const;
  /// Folds `params` into the average; `updates_done` counts earlier updates.
  void Update(const Vector& params, int64_t updates_done);

  /// The averaged parameters.
  const Vector& values() const { return values_; }
  /// Replaces the averaged parameters (for resuming); size must match (throws otherwise).
  void Restore(const Vector& values);

 private:
  EmaConfig config_;
  Vector values_;
};

}  // namespace sgad
