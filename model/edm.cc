#include "model/edm.h"

#include <cmath>
#include <stdexcept>

namespace sgad {

EdmScheduler::EdmScheduler(const EdmConfig& config) : config_(config) {
  if (!(config.sigma_min > 0 && config.sigma_min < config.sigma_max) || config.num_steps < 1) {
    throw std::invalid_argument("EdmScheduler: need 0 < sigma_min < sigma_max and num_steps >= 1");
  }
  const int n = config.num_steps;
  const double inv_rho = 1.0 / config.rho;
  const double hi = std::pow(config.sigma_max, inv_rho), lo = std::pow(config.sigma_min, inv_rho);
  for (int i = 0; i < n; ++i) {
    const double f = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
    sigmas_.push_back(std::pow(hi + f * (lo - hi), config.rho));
  }
  sigmas_.push_back(0.0);
}

int EdmScheduler::evaluations() const {
  return config_.solver == "heun" ? 2 * config_.num_steps - 1 : config_.num_steps;
}

EdmScheduler::Preconditioning EdmScheduler::Precondition(double sigma) const {
  const double sd2 = config_.sigma_data * config_.sigma_data;
  const double s2 = sigma * sigma;
  Preconditioning p;
  p.c_skip = sd2 / (s2 + sd2);
  p.c_out = sigma * config_.sigma_data / std::sqrt(s2 + sd2);
  p.c_in = 1.0 / std::sqrt(s2 + sd2);
  p.level = 25.0 * std::log(sigma);
  return p;
}

void EdmScheduler::MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const {
  const Eigen::Index batch = x0.cols();
  PrepareBatch(x0, out);  // weight lambda(sigma) * c_out^2 = 1
  Vector noise(x0.rows());
  for (Eigen::Index b = 0; b < batch; ++b) {
    const double sigma = std::exp(config_.p_mean + config_.p_std * rng.Normal());
    const Preconditioning p = Precondition(sigma);
    for (Eigen::Index r = 0; r < x0.rows(); ++r) noise[r] = static_cast<float>(rng.Normal());
    const Vector x = x0.col(b) + static_cast<float>(sigma) * noise;
    out->input.col(b) = static_cast<float>(p.c_in) * x;
    out->target.col(b) = (x0.col(b) - static_cast<float>(p.c_skip) * x) / static_cast<float>(p.c_out);
    out->level[b] = static_cast<float>(p.level);
  }
}

void EdmScheduler::Denoise(const ModelFn& model, const Matrix& x, double sigma,
                           Matrix* denoised) const {
  const Preconditioning p = Precondition(sigma);
  Matrix f;
  model(static_cast<float>(p.c_in) * x, Vector::Constant(x.cols(), static_cast<float>(p.level)), &f);
  *denoised = static_cast<float>(p.c_skip) * x + static_cast<float>(p.c_out) * f;
}

Matrix EdmScheduler::Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                            const SampleOptions& options, StepHook* hook) const {
  const int n = num_steps();
  const bool heun = config_.solver == "heun";
  Matrix x = InitialSample(dim, rngs, options, 1.0,
                           sigmas_.at(static_cast<size_t>(std::max(options.first_step, 0))));
  Matrix denoised, d, x_next, denoised2;
  for (int i = options.first_step; i < n; ++i) {
    const double sigma = sigmas_[static_cast<size_t>(i)];
    const double sigma_next = sigmas_[static_cast<size_t>(i) + 1];
    StepContext ctx;
    ctx.step = i;
    ctx.num_steps = n;
    ctx.kind = Prediction::kSample;
    ctx.noise_scale = sigma;
    Denoise(model, x, sigma, &denoised);
    NotifyPrediction(hook, ctx, &x, &denoised);
    d = (x - denoised) / static_cast<float>(sigma);
    x_next = x + static_cast<float>(sigma_next - sigma) * d;
    if (heun && sigma_next > 0) {
      StepContext corrector = ctx;
      corrector.stage = 1;
      corrector.noise_scale = sigma_next;
      Denoise(model, x_next, sigma_next, &denoised2);
      NotifyPrediction(hook, corrector, &x_next, &denoised2);
      x_next = x + static_cast<float>(0.5 * (sigma_next - sigma)) *
                       (d + (x_next - denoised2) / static_cast<float>(sigma_next));
    }
    x.swap(x_next);
    ctx.noise_scale = sigma_next;
    NotifyStepEnd(hook, ctx, &x, &denoised);
  }
  return x;
}

}  // namespace sgad
