#pragma once

// Flow matching with the linear (rectified) path x_t = t x1 + (1 - t) eps, t from 0
// (noise) to 1 (data), as GR00T-N1 / pi0 use it: the network predicts the velocity
// x1 - eps and samples integrate dx/dt = v(x, t) with Euler steps.

#include "model/scheduler.h"

namespace sgad {

/// Flow-matching training (t ~ U[0, 1), target x1 - eps) and Euler sampling over
/// t_i = i / K. The network sees level = 100 t.
class FlowMatchingScheduler final : public Scheduler {
 public:
  /// Uses config.num_steps (K).
  explicit FlowMatchingScheduler(const FlowConfig& config);

  std::string name() const override { return "flow"; }
  Prediction prediction() const override { return Prediction::kVelocity; }
  int num_steps() const override { return config_.num_steps; }
  void MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const override;
  Matrix Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                const SampleOptions& options = {}, StepHook* hook = nullptr) const override;

  /// The level the network sees at flow time t.
  static double Level(double t) { return 100.0 * t; }

 private:
  FlowConfig config_;
};

}  // namespace sgad
