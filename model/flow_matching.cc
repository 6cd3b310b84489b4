#include "model/flow_matching.h"

#include <stdexcept>

namespace sgad {

FlowMatchingScheduler::FlowMatchingScheduler(const FlowConfig& config) : config_(config) {
  if (config.num_steps < 1) throw std::invalid_argument("FlowMatchingScheduler: num_steps < 1");
}

void FlowMatchingScheduler::MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const {
  const Eigen::Index batch = x0.cols();
  PrepareBatch(x0, out);
  Vector noise(x0.rows());
  for (Eigen::Index b = 0; b < batch; ++b) {
    const double t = rng.Uniform();
    for (Eigen::Index r = 0; r < x0.rows(); ++r) noise[r] = static_cast<float>(rng.Normal());
    out->input.col(b) = static_cast<float>(t) * x0.col(b) + static_cast<float>(1.0 - t) * noise;
    out->target.col(b) = x0.col(b) - noise;
    out->level[b] = static_cast<float>(Level(t));
  }
}

Matrix FlowMatchingScheduler::Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                                     const SampleOptions& options, StepHook* hook) const {
  const int k = num_steps();
  const double dt = 1.0 / k;
  const double t_first = dt * options.first_step;
  Matrix x = InitialSample(dim, rngs, options, t_first, 1.0 - t_first);
  Matrix v;
  for (int i = options.first_step; i < k; ++i) {
    const double t = dt * i;
    model(x, Vector::Constant(x.cols(), static_cast<float>(Level(t))), &v);
    StepContext ctx;
    ctx.step = i;
    ctx.num_steps = k;
    ctx.kind = Prediction::kVelocity;
    ctx.signal_scale = t;
    ctx.noise_scale = 1.0 - t;
    NotifyPrediction(hook, ctx, &x, &v);
    x += static_cast<float>(dt) * v;
    ctx.signal_scale = t + dt;
    ctx.noise_scale = 1.0 - (t + dt);
    NotifyStepEnd(hook, ctx, &x, &v);
  }
  return x;
}

}  // namespace sgad
