#include "simulator/perturbation.h"

#include <cmath>
#include <stdexcept>

namespace sgad {

ActionNoise::ActionNoise(const ActionNoiseConfig& config, Eigen::VectorXd low,
                         Eigen::VectorXd high)
    : config_(config) {
  ValidateConfig(config_);
  if (low.size() != high.size() || low.size() == 0 || ((high - low).array() <= 0.0).any()) {
    throw std::invalid_argument("ActionNoise: action bounds must be non-empty with low < high");
  }
  half_range_ = 0.5 * (high - low);
}

void ActionNoise::Reset() { state_.resize(0); }

Eigen::VectorXd ActionNoise::Apply(const Eigen::VectorXd& action, std::mt19937_64& rng) {
  if (action.size() != half_range_.size()) {
    throw std::invalid_argument("ActionNoise::Apply: action has " +
                                std::to_string(action.size()) + " dims, expected " +
                                std::to_string(half_range_.size()));
  }
  if (config_.type == "none" || config_.sigma == 0.0) return action;
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd e(action.size());
  for (Eigen::Index i = 0; i < e.size(); ++i) e[i] = normal(rng);
  if (config_.type == "gaussian") {
    state_ = e;
  } else if (state_.size() == 0) {
    state_ = e;  // stationary start: unit variance
  } else {
    const double rho = config_.correlation;
    state_ = rho * state_ + std::sqrt(1.0 - rho * rho) * e;
  }
  return action + config_.sigma * half_range_.cwiseProduct(state_);
}

}  // namespace sgad
