#pragma once

// Candidate selection of the sampling baselines (as bidirectional decoding defines them).
// Pure functions on unnormalized chunks (A x H), so they can be checked by hand.

#include <vector>

#include <Eigen/Core>

#include "service/samplers/overlap.h"

namespace sgad {

/// Coherence distance of each candidate to the prior: sum_j w_j ||a_{first+j} - prior_{first+j+h}||_2
/// with w = CoherenceWeights(overlap, decay). Empty overlap: all zeros.
std::vector<double> PriorDistances(const std::vector<Eigen::MatrixXd>& candidates,
                                   const Eigen::MatrixXd& prior, const ChunkOverlap& overlap,
                                   double decay);

/// Distance between two chunks: the mean over steps of the per-step L2 norm.
double ChunkDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// Index of the smallest value (the first one on ties). Throws on an empty vector.
int ArgMin(const std::vector<double>& values);

/// Forward contrast scores of the strong candidates, lower is better:
///   score_i = mean distance to the nearest `num_positive` other strong candidates
///           - mean distance to the nearest `num_negative` weak candidates.
/// The negative term is taken per strong candidate, as BID intends; the reference code
/// computes it per weak candidate and subtracts it index-wise (a bug not copied here).
/// Counts are clamped to what exists; a count of 0 drops the term.
std::vector<double> ContrastScores(const std::vector<Eigen::MatrixXd>& strong,
                                   const std::vector<Eigen::MatrixXd>& weak, int num_positive,
                                   int num_negative);

/// Outcome of BID selection.
struct BidChoice {
  int index = 0;                   ///< chosen strong candidate
  std::vector<double> scores;      ///< per strong candidate; +inf for those filtered out
};

/// Bidirectional decoding: with a prior, keep the max(1, N/num_modes) most coherent
/// candidates of each policy (backward), then among the kept strong ones minimize
/// d_prior + d_pos - d_neg (forward), with d_pos over the nearest K/2 other kept strong
/// candidates and d_neg over the nearest K/2 kept weak ones (K kept). Without a prior
/// (prior == nullptr) nothing is filtered and d_prior = 0.
BidChoice SelectBid(const std::vector<Eigen::MatrixXd>& strong,
                    const std::vector<Eigen::MatrixXd>& weak, const Eigen::MatrixXd* prior,
                    const ChunkOverlap& overlap, double decay, int num_modes);

/// The BID variant of the paper's reference code: the contrast of every strong candidate
/// over all candidates, d_pos over its nearest max(1, N/factor - 1) other strong ones and
/// d_neg over its nearest max(1, N/factor) weak ones (nothing filtered first); with a prior,
/// keep the `factor` strong candidates nearest the prior and among them minimize d_prior +
/// d_pos - d_neg; without one, minimize d_pos - d_neg over all. (The reference's counts are
/// N/factor - 1 and N/factor; for N < 2 factor its positive term is an empty mean, so at
/// least one of each is used here.) Throws std::invalid_argument for no strong candidates
/// or factor < 1.
BidChoice SelectBidFork(const std::vector<Eigen::MatrixXd>& strong,
                        const std::vector<Eigen::MatrixXd>& weak, const Eigen::MatrixXd* prior,
                        const ChunkOverlap& overlap, double decay, int factor);

}  // namespace sgad
