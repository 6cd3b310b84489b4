#include "service/samplers/overlap.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sgad {

ChunkOverlap ChunkOverlap::Of(int horizon, int obs_horizon, int executed) {
  if (obs_horizon < 1 || obs_horizon > horizon || executed < 0) {
    throw std::invalid_argument("ChunkOverlap: need 1 <= To <= H and h >= 0, got H=" +
                                std::to_string(horizon) + " To=" + std::to_string(obs_horizon) +
                                " h=" + std::to_string(executed));
  }
  ChunkOverlap o;
  o.first = obs_horizon - 1;
  o.last = horizon - 1 - executed;
  o.shift = executed;
  return o;
}

Eigen::VectorXd GuidanceWeights(const ChunkOverlap& overlap, double decay) {
  Eigen::VectorXd w(overlap.size());
  for (int j = 0; j < overlap.size(); ++j) w[j] = std::pow(decay, j);
  return w;
}

Eigen::VectorXd CoherenceWeights(const ChunkOverlap& overlap, double decay) {
  Eigen::VectorXd w = GuidanceWeights(overlap, decay);
  const double total = w.sum();
  if (total > 0) w /= total;
  return w;
}

Eigen::MatrixXd ShiftPrior(const Eigen::MatrixXd& prior, int executed) {
  if (executed < 0) throw std::invalid_argument("ShiftPrior: negative shift");
  const Eigen::Index h = prior.cols();
  Eigen::MatrixXd shifted(prior.rows(), h);
  for (Eigen::Index k = 0; k < h; ++k) {
    shifted.col(k) = prior.col(std::min<Eigen::Index>(k + executed, h - 1));
  }
  return shifted;
}

}  // namespace sgad
