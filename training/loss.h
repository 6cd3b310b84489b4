#pragma once

// The training loss shared by every scheduler: a per-sample weighted mean squared error
// between the network output and the scheduler's target.

#include <Eigen/Core>

#include "model/parameters.h"

namespace sgad {

/// Sum over the columns b given of weight[b] * mean_d (pred - target)^2, divided by
/// `batch_size` (the full batch, so shards of one batch add up to the batch mean).
/// With `row_mask` (one 0/1 entry per row), rows with 0 add nothing (their error is
/// zeroed; the mean still divides by all rows). Writes dLoss/dpred into *dpred.
/// Thread-safe.
template <typename S>
S WeightedMseLoss(const Eigen::Ref<const MatrixT<S>>& pred, const Eigen::Ref<const MatrixT<S>>& target,
                  const Eigen::Ref<const VectorT<S>>& weight, Eigen::Index batch_size,
                  MatrixT<S>* dpred, const VectorT<S>* row_mask = nullptr) {
  const S denom = static_cast<S>(pred.rows()) * static_cast<S>(batch_size);
  MatrixT<S> diff = pred - target;
  if (row_mask) diff.array().colwise() *= row_mask->array();
  *dpred = (diff.array().rowwise() * (S(2) * weight.transpose().array() / denom)).matrix();
  return (diff.array().square().colwise().sum() * weight.transpose().array()).sum() / denom;
}

}  // namespace sgad
