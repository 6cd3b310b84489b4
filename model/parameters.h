#pragma once

// Named parameter tensors stored in one flat vector, so optimizers, EMA and
// checkpoints treat every network alike.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sgad {

/// Dense column-major matrix of scalar S; samples are columns throughout the core.
template <typename S>
using MatrixT = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
/// Dense column vector of scalar S.
template <typename S>
using VectorT = Eigen::Matrix<S, Eigen::Dynamic, 1>;
/// Single-precision matrix: the type of training and inference.
using Matrix = MatrixT<float>;
/// Single-precision vector.
using Vector = VectorT<float>;

/// One tensor of a layout: a matrix (rows x cols) or a vector (rows), at `offset` in
/// the flat vector, stored column-major there.
struct TensorSpec {
  std::string name;         ///< layer path, e.g. "blocks/0/fc1/weight"
  int rows = 0;             ///< first dimension
  int cols = 1;             ///< second dimension (1 for vectors)
  bool is_vector = false;   ///< rank 1 (a bias) rather than rank 2
  Eigen::Index offset = 0;  ///< first element in the flat vector

  /// Number of elements.
  Eigen::Index size() const { return static_cast<Eigen::Index>(rows) * cols; }
  /// The shape as stored in files: {rows} or {rows, cols}.
  std::vector<int64_t> shape() const;
};

/// The ordered list of a network's tensors. Built once when the network is made;
/// immutable afterwards and thread-safe for reads.
class ParameterLayout {
 public:
  /// Appends a rows x cols matrix; returns its index. Throws on a duplicate name.
  int AddMatrix(const std::string& name, int rows, int cols);
  /// Appends a vector of n elements; returns its index.
  int AddVector(const std::string& name, int n);

  /// All tensors, in order.
  const std::vector<TensorSpec>& tensors() const { return tensors_; }
  /// The tensor at index i.
  const TensorSpec& tensor(int i) const { return tensors_.at(static_cast<size_t>(i)); }
  /// Total elements over all tensors (the flat vector's size).
  Eigen::Index size() const { return size_; }

 private:
  int Add(TensorSpec spec);
  std::vector<TensorSpec> tensors_;
  Eigen::Index size_ = 0;
};

/// A writable view of tensor `spec` inside flat vector `flat`.
template <typename S>
Eigen::Map<MatrixT<S>> TensorView(VectorT<S>& flat, const TensorSpec& spec) {
  return Eigen::Map<MatrixT<S>>(flat.data() + spec.offset, spec.rows, spec.cols);
}
/// A read-only view of tensor `spec` inside flat vector `flat`.
template <typename S>
Eigen::Map<const MatrixT<S>> TensorView(const VectorT<S>& flat, const TensorSpec& spec) {
  return Eigen::Map<const MatrixT<S>>(flat.data() + spec.offset, spec.rows, spec.cols);
}

}  // namespace sgad
