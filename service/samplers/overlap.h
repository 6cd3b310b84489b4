#pragma once

// Alignment of a new action chunk with the previous one (the prior).
//
// A chunk predicted at control step t has index k standing for step t-To+1+k, and
// execution starts at index To-1. After h executed steps a new chunk is predicted; its
// index k lines up with the prior's index k+h. The overlap used to compare them runs
// from the first executed index To-1 to H-1-h (empty when h >= H-To+1).

#include <Eigen/Core>

namespace sgad {

/// The overlap of a new chunk with its prior, in new-chunk indices [first, last].
struct ChunkOverlap {
  int first = 0;  ///< first index compared (To-1)
  int last = -1;  ///< last index compared (H-1-h)
  int shift = 0;  ///< h: prior index = new index + shift

  /// Overlap for horizon H, observation horizon To, and h steps executed since the prior.
  /// Throws std::invalid_argument unless 1 <= To <= H and h >= 0.
  static ChunkOverlap Of(int horizon, int obs_horizon, int executed);
  /// True when nothing overlaps.
  bool empty() const { return last < first; }
  /// Number of overlapping indices.
  int size() const { return empty() ? 0 : last - first + 1; }
};

/// Self-GAD weights over the overlap, w_j = decay^j for j = 0..size-1 (index first+j).
Eigen::VectorXd GuidanceWeights(const ChunkOverlap& overlap, double decay);

/// Coherence weights over the overlap, decay^j normalized to sum to 1.
Eigen::VectorXd CoherenceWeights(const ChunkOverlap& overlap, double decay);

/// The prior (A x H) shifted into new-chunk indices: column k holds prior column k+h,
/// and columns past the prior's end repeat its last action. Used by warm start and
/// temporal ensembling.
Eigen::MatrixXd ShiftPrior(const Eigen::MatrixXd& prior, int executed);

}  // namespace sgad
