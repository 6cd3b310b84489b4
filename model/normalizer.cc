#include "model/normalizer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sgad {

Normalizer::Normalizer(Eigen::VectorXd min, Eigen::VectorXd max)
    : min_(std::move(min)), max_(std::move(max)) {
  if (min_.size() != max_.size()) {
    throw std::invalid_argument("Normalizer: min has " + std::to_string(min_.size()) +
                                " dims but max has " + std::to_string(max_.size()));
  }
  scale_.resize(min_.size());
  offset_.resize(min_.size());
  for (Eigen::Index i = 0; i < min_.size(); ++i) {
    if (!std::isfinite(min_[i]) || !std::isfinite(max_[i]) || min_[i] > max_[i]) {
      throw std::invalid_argument("Normalizer: bad limits for dim " + std::to_string(i) + ": [" +
                                  std::to_string(min_[i]) + ", " + std::to_string(max_[i]) + "]");
    }
    const double range = max_[i] - min_[i];
    if (range < kRangeEps) {
      scale_[i] = 1.0;
      offset_[i] = -min_[i];
    } else {
      scale_[i] = 2.0 / range;
      offset_[i] = -1.0 - scale_[i] * min_[i];
    }
  }
}

Normalizer Normalizer::Fit(const Eigen::MatrixXd& data, double min_range) {
  if (data.cols() == 0) throw std::invalid_argument("Normalizer::Fit: no samples");
  if (!data.allFinite()) throw std::invalid_argument("Normalizer::Fit: data is not finite");
  if (!std::isfinite(min_range) || min_range < 0.0) {
    throw std::invalid_argument("Normalizer::Fit: min_range must be finite and >= 0, got " +
                                std::to_string(min_range));
  }
  Eigen::VectorXd lo = data.rowwise().minCoeff(), hi = data.rowwise().maxCoeff();
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    const double range = hi[i] - lo[i];
    if (range < kRangeEps || range >= min_range) continue;  // constant, or wide enough
    const double mid = 0.5 * (lo[i] + hi[i]);
    lo[i] = mid - 0.5 * min_range;
    hi[i] = mid + 0.5 * min_range;
  }
  return Normalizer(std::move(lo), std::move(hi));
}

Eigen::MatrixXd Normalizer::Normalize(const Eigen::MatrixXd& x) const {
  if (x.rows() != dim()) {
    throw std::invalid_argument("Normalizer::Normalize: expected " + std::to_string(dim()) +
                                " rows, got " + std::to_string(x.rows()));
  }
  return (x.array().colwise() * scale_.array()).colwise() + offset_.array();
}

Eigen::MatrixXd Normalizer::Unnormalize(const Eigen::MatrixXd& y) const {
  if (y.rows() != dim()) {
    throw std::invalid_argument("Normalizer::Unnormalize: expected " + std::to_string(dim()) +
                                " rows, got " + std::to_string(y.rows()));
  }
  return (y.array().colwise() - offset_.array()).colwise() / scale_.array();
}

}  // namespace sgad
