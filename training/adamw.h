#pragma once

// AdamW (decoupled weight decay, PyTorch semantics) and the cosine learning-rate
// schedule with linear warm-up (diffusers' get_cosine_schedule_with_warmup).

#include <cstdint>

#include "model/parameters.h"
#include "model/policy_config.h"

namespace sgad {

/// AdamW over a flat parameter vector. Per step: p -= lr*wd*p; then the bias-corrected
/// Adam update p -= lr * m_hat / (sqrt(v_hat) + eps). Not thread-safe.
class AdamW {
 public:
  /// An optimizer for `size` parameters with zeroed moments.
  AdamW(const OptimizerConfig& config, Eigen::Index size);

  /// One update of `params` with gradient `grad` at learning rate `lr`.
  void Step(Vector* params, const Vector& grad, double lr);

  /// Number of steps taken.
  int64_t step() const { return step_; }
  /// First moments.
  const Vector& m() const { return m_; }
  /// Second moments.
  const Vector& v() const { return v_; }
  /// Restores a saved state (for resuming); sizes must match (throws otherwise).
  void Restore(int64_t step, const Vector& m, const Vector& v);

 private:
  OptimizerConfig config_;
  Vector m_, v_;
  int64_t step_ = 0;
};

/// Learning rate at optimizer step `step` (0-based) of `total`: linear warm-up from 0 to
/// `peak` over `warmup` steps, then half a cosine down to 0 at `total`. Thread-safe.
double CosineWarmupLr(double peak, int64_t step, int64_t warmup, int64_t total);

}  // namespace sgad
