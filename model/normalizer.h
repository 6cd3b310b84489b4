#pragma once

// Per-dimension min-max normalization to [-1, 1] (Diffusion Policy's "limits" mode).

#include <Eigen/Core>

namespace sgad {

/// Maps each dimension's [min, max] onto [-1, 1]: y = scale * x + offset. A dimension
/// whose range is below `kRangeEps` is "constant": it gets scale 1 and an offset that
/// maps its min to 0, so it is never divided by ~0. Immutable after construction;
/// thread-safe for concurrent reads.
class Normalizer {
 public:
  /// Ranges below this are treated as constant (same as Diffusion Policy's range_eps).
  static constexpr double kRangeEps = 1e-4;

  /// An empty normalizer (dim 0).
  Normalizer() = default;
  /// From per-dimension limits; sizes must match and min <= max (throws otherwise).
  Normalizer(Eigen::VectorXd min, Eigen::VectorXd max);
  /// Fits the limits to `data` (dim x samples); throws on no samples or non-finite data.
  /// A dimension whose range is at least kRangeEps but below `min_range` (data units) has
  /// its limits widened about their midpoint to `min_range`, so a value slightly outside
  /// what training saw does not map far outside [-1, 1]; 0 keeps the fitted limits.
  static Normalizer Fit(const Eigen::MatrixXd& data, double min_range = 0.0);

  /// Number of dimensions.
  int dim() const { return static_cast<int>(min_.size()); }
  /// Normalizes `x` (dim x n, any units) in place-free fashion.
  Eigen::MatrixXd Normalize(const Eigen::MatrixXd& x) const;
  /// Inverse of Normalize.
  Eigen::MatrixXd Unnormalize(const Eigen::MatrixXd& y) const;

  /// Per-dimension minimum seen when fitting (data units).
  const Eigen::VectorXd& min() const { return min_; }
  /// Per-dimension maximum seen when fitting (data units).
  const Eigen::VectorXd& max() const { return max_; }
  /// y = scale .* x + offset.
  const Eigen::VectorXd& scale() const { return scale_; }
  /// See scale().
  const Eigen::VectorXd& offset() const { return offset_; }

 private:
  Eigen::VectorXd min_, max_, scale_, offset_;
};

}  // namespace sgad
