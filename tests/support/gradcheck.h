#pragma once

// Finite-difference gradient checking for the layer and network tests (double precision).

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "model/rng.h"

namespace sgad::testing {

/// Up to `max_count` distinct indices in [0, n), drawn with `rng` (all when n is small).
inline std::vector<Eigen::Index> SampleIndices(Eigen::Index n, int max_count, Rng& rng) {
  std::vector<Eigen::Index> all(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) all[static_cast<size_t>(i)] = i;
  for (Eigen::Index i = n - 1; i > 0; --i) {
    std::swap(all[static_cast<size_t>(i)], all[static_cast<size_t>(rng.UniformInt(i + 1))]);
  }
  all.resize(static_cast<size_t>(std::min<Eigen::Index>(n, max_count)));
  return all;
}

/// The largest relative error |a - n| / max(|a| + |n|, floor) between `analytic` and the
/// central difference n of `loss` at `theta` over the coordinates `indices` (step h).
/// floor = 1e-3 * max |a| over the coordinates: a coordinate whose gradient is ~0 (e.g.
/// at Mish's minimum) is judged against the gradient's scale, not against round-off.
inline double MaxRelativeError(const std::function<double(const Eigen::VectorXd&)>& loss,
                               Eigen::VectorXd theta, const Eigen::VectorXd& analytic,
                               const std::vector<Eigen::Index>& indices, double h = 1e-5) {
  double scale = 0;
  for (Eigen::Index i : indices) scale = std::max(scale, std::abs(analytic[i]));
  const double floor = std::max(1e-3 * scale, 1e-12);
  double worst = 0;
  for (Eigen::Index i : indices) {
    const double saved = theta[i];
    theta[i] = saved + h;
    const double up = loss(theta);
    theta[i] = saved - h;
    const double down = loss(theta);
    theta[i] = saved;
    const double numeric = (up - down) / (2 * h);
    const double err = std::abs(analytic[i] - numeric) /
                       std::max(std::abs(analytic[i]) + std::abs(numeric), floor);
    worst = std::max(worst, err);
  }
  return worst;
}

/// A matrix of standard normal entries drawn from `rng`.
inline Eigen::MatrixXd RandomMatrix(Eigen::Index rows, Eigen::Index cols, Rng& rng, double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.Normal();
  return m;
}

}  // namespace sgad::testing
