#include "training/adamw.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {

AdamW::AdamW(const OptimizerConfig& config, Eigen::Index size)
    : config_(config), m_(Vector::Zero(size)), v_(Vector::Zero(size)) {}

void AdamW::Step(Vector* params, const Vector& grad, double lr) {
  if (params->size() != m_.size() || grad.size() != m_.size()) {
    throw std::invalid_argument("AdamW::Step: size mismatch");
  }
  ++step_;
  const double b1 = config_.beta1, b2 = config_.beta2;
  const double bc1 = 1.0 - std::pow(b1, static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(b2, static_cast<double>(step_));
  const float step_size = static_cast<float>(lr / bc1);
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
  const float decay = static_cast<float>(1.0 - lr * config_.weight_decay);
  const float eps = static_cast<float>(config_.eps);
  m_ = static_cast<float>(b1) * m_ + static_cast<float>(1.0 - b1) * grad;
  v_ = static_cast<float>(b2) * v_ + static_cast<float>(1.0 - b2) * grad.cwiseAbs2();
  params->array() = params->array() * decay -
                    step_size * m_.array() / (v_.array().sqrt() * inv_sqrt_bc2 + eps);
}

void AdamW::Restore(int64_t step, const Vector& m, const Vector& v) {
  if (m.size() != m_.size() || v.size() != v_.size() || step < 0) {
    throw std::invalid_argument("AdamW::Restore: state does not match the parameters");
  }
  step_ = step;
  m_ = m;
  v_ = v;
}

double CosineWarmupLr(double peak, int64_t step, int64_t warmup, int64_t total) {
  if (step < warmup) return peak * static_cast<double>(step) / static_cast<double>(warmup);
  const double span = static_cast<double>(std::max<int64_t>(1, total - warmup));
  const double progress = std::min(1.0, static_cast<double>(step - warmup) / span);
  return peak * 0.5 * (1.0 + std::cos(M_PI * progress));
}

}  // namespace sgad
