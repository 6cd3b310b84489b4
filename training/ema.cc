#include "training/ema.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sgad {

double Ema::Decay(int64_t updates_done) const {
  const int64_t s = std::max<int64_t>(0, updates_done - config_.update_after_step - 1);
  if (s <= 0) return 0.0;
  const double value = 1.0 - std::pow(1.0 + static_cast<double>(s) / config_.inv_gamma,
                                      -config_.power);
  return std::clamp(value, config_.min_decay, config_.max_decay);
}

void Ema::Update(const Vector& params, int64_t updates_done) {
  if (params.size() != values_.size()) throw std::invalid_argument("Ema::Update: size mismatch");
  const float d = static_cast<float>(Decay(updates_done));
  values_ = d * values_ + (1.0f - d) * params;
}

void Ema::Restore(const Vector& values) {
  if (values.size() != values_.size()) throw std::invalid_argument("Ema::Restore: size mismatch");
  values_ = values;
}

}  // namespace sgad
