#include "model/ddpm.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {

NoiseSchedule NoiseSchedule::Make(const DiffusionConfig& config) {
  const int n = config.num_train_steps;
  if (n < 1) throw std::invalid_argument("NoiseSchedule: num_train_steps must be >= 1");
  NoiseSchedule s;
  s.betas.resize(static_cast<size_t>(n));
  if (config.beta_schedule == "squaredcos_cap_v2") {
    const auto alpha_bar = [](double t) {
      const double c = std::cos((t + 0.008) / 1.008 * M_PI / 2.0);
      return c * c;
    };
    for (int i = 0; i < n; ++i) {
      const double t1 = static_cast<double>(i) / n, t2 = static_cast<double>(i + 1) / n;
      s.betas[static_cast<size_t>(i)] = std::min(1.0 - alpha_bar(t2) / alpha_bar(t1), 0.999);
    }
  } else if (config.beta_schedule == "linear") {
    for (int i = 0; i < n; ++i) {
      const double f = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
      s.betas[static_cast<size_t>(i)] = config.beta_start + f * (config.beta_end - config.beta_start);
    }
  } else {
    throw std::invalid_argument("NoiseSchedule: unknown beta_schedule '" + config.beta_schedule + "'");
  }
  s.alpha_bars.resize(s.betas.size());
  double prod = 1.0;
  for (size_t i = 0; i < s.betas.size(); ++i) {
    prod *= 1.0 - s.betas[i];
    s.alpha_bars[i] = prod;
  }
  return s;
}

DiscreteDiffusionScheduler::DiscreteDiffusionScheduler(const DiffusionConfig& config,
                                                       std::vector<int> timesteps)
    : config_(config), schedule_(NoiseSchedule::Make(config)), timesteps_(std::move(timesteps)) {}

void DiscreteDiffusionScheduler::MakeTrainingBatch(const Matrix& x0, Rng& rng,
                                                   TrainingBatch* out) const {
  const Eigen::Index batch = x0.cols();
  PrepareBatch(x0, out);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const int t = static_cast<int>(rng.UniformInt(schedule_.size()));
    const double ab = schedule_.AlphaBar(t);
    for (Eigen::Index r = 0; r < x0.rows(); ++r) out->target(r, b) = static_cast<float>(rng.Normal());
    out->input.col(b) = static_cast<float>(std::sqrt(ab)) * x0.col(b) +
                        static_cast<float>(std::sqrt(1.0 - ab)) * out->target.col(b);
    out->level[b] = static_cast<float>(t);
  }
}

Matrix DiscreteDiffusionScheduler::Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                                          const SampleOptions& options, StepHook* hook) const {
  const int k = num_steps();
  const Eigen::Index batch = static_cast<Eigen::Index>(rngs->size());
  const double ab_first = schedule_.AlphaBar(timesteps_.at(static_cast<size_t>(
      std::clamp(options.first_step, 0, k - 1))));
  Matrix x = InitialSample(dim, rngs, options, std::sqrt(ab_first), std::sqrt(1.0 - ab_first));
  Matrix eps, x0;
  for (int i = options.first_step; i < k; ++i) {
    const int t = timesteps_[static_cast<size_t>(i)];
    const int t_prev = i + 1 < k ? timesteps_[static_cast<size_t>(i) + 1] : -1;
    const double ab = schedule_.AlphaBar(t), ab_prev = schedule_.AlphaBar(t_prev);
    model(x, Vector::Constant(batch, static_cast<float>(t)), &eps);

    StepContext ctx;
    ctx.step = i;
    ctx.num_steps = k;
    ctx.kind = Prediction::kEpsilon;
    ctx.signal_scale = std::sqrt(ab);
    ctx.noise_scale = std::sqrt(1.0 - ab);
    NotifyPrediction(hook, ctx, &x, &eps);

    x0 = (x - static_cast<float>(ctx.noise_scale) * eps) / static_cast<float>(ctx.signal_scale);
    if (config_.clip_sample) x0 = x0.cwiseMax(-1.0f).cwiseMin(1.0f);
    const Coefficients c = StepCoefficients(t, t_prev);
    x = static_cast<float>(c.x0) * x0 + static_cast<float>(c.xt) * x;
    if (c.std > 0) x += static_cast<float>(c.std) * NormalDraws(dim, rngs);

    ctx.signal_scale = std::sqrt(ab_prev);
    ctx.noise_scale = std::sqrt(1.0 - ab_prev);
    NotifyStepEnd(hook, ctx, &x, &eps);
  }
  return x;
}

namespace {

std::vector<int> AllTimesteps(int n) {
  std::vector<int> ts(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ts[static_cast<size_t>(i)] = n - 1 - i;
  return ts;
}

std::vector<int> DdimTimesteps(const DiffusionConfig& config) {
  const int k = config.ddim_steps, n = config.num_train_steps;
  if (k < 1 || k > n) {
    throw std::invalid_argument("DdimScheduler: ddim_steps " + std::to_string(k) +
                                " must be in [1, num_train_steps=" + std::to_string(n) + "]");
  }
  const int ratio = n / k;
  std::vector<int> ts(static_cast<size_t>(k));
  for (int i = 0; i < k; ++i) ts[static_cast<size_t>(i)] = (k - 1 - i) * ratio;
  return ts;
}

}  // namespace

DdpmScheduler::DdpmScheduler(const DiffusionConfig& config)
    : DiscreteDiffusionScheduler(config, AllTimesteps(config.num_train_steps)) {}

DiscreteDiffusionScheduler::Coefficients DdpmScheduler::StepCoefficients(int t, int t_prev) const {
  const double ab = schedule_.AlphaBar(t), ab_prev = schedule_.AlphaBar(t_prev);
  const double alpha = ab / ab_prev, beta = 1.0 - alpha;
  Coefficients c;
  c.x0 = std::sqrt(ab_prev) * beta / (1.0 - ab);
  c.xt = std::sqrt(alpha) * (1.0 - ab_prev) / (1.0 - ab);
  if (t > 0) c.std = std::sqrt(std::max((1.0 - ab_prev) / (1.0 - ab) * beta, 1e-20));
  return c;
}

DdimScheduler::DdimScheduler(const DiffusionConfig& config)
    : DiscreteDiffusionScheduler(config, DdimTimesteps(config)) {}

DiscreteDiffusionScheduler::Coefficients DdimScheduler::StepCoefficients(int t, int t_prev) const {
  const double ab = schedule_.AlphaBar(t), ab_prev = schedule_.AlphaBar(t_prev);
  const double variance = (1.0 - ab_prev) / (1.0 - ab) * (1.0 - ab / ab_prev);
  Coefficients c;
  c.std = config_.ddim_eta * std::sqrt(std::max(variance, 0.0));
  // x_prev = sqrt(ab_prev) x0 + dir * eps', eps' = (x_t - sqrt(ab) x0) / sqrt(1 - ab).
  const double dir = std::sqrt(std::max(1.0 - ab_prev - c.std * c.std, 0.0));
  c.xt = dir / std::sqrt(1.0 - ab);
  c.x0 = std::sqrt(ab_prev) - dir * std::sqrt(ab) / std::sqrt(1.0 - ab);
  return c;
}

}  // namespace sgad
