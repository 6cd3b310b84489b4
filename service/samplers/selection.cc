#include "service/samplers/selection.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace sgad {
namespace {

/// Mean of the `count` smallest values (0 if count == 0).
double MeanOfSmallest(std::vector<double> values, int count) {
  count = std::min<int>(count, static_cast<int>(values.size()));
  if (count <= 0) return 0.0;
  std::partial_sort(values.begin(), values.begin() + count, values.end());
  return std::accumulate(values.begin(), values.begin() + count, 0.0) / count;
}

/// Indices of the `count` smallest values, ascending by value (stable on ties).
std::vector<int> SmallestIndices(const std::vector<double>& values, int count) {
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  order.resize(std::min<size_t>(order.size(), static_cast<size_t>(count)));
  return order;
}

template <typename T>
std::vector<T> Pick(const std::vector<T>& all, const std::vector<int>& indices) {
  std::vector<T> out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(all[static_cast<size_t>(i)]);
  return out;
}

}  // namespace

std::vector<double> PriorDistances(const std::vector<Eigen::MatrixXd>& candidates,
                                   const Eigen::MatrixXd& prior, const ChunkOverlap& overlap,
                                   double decay) {
  const Eigen::VectorXd w = CoherenceWeights(overlap, decay);
  std::vector<double> out;
  out.reserve(candidates.size());
  for (const Eigen::MatrixXd& c : candidates) {
    if (c.rows() != prior.rows() || c.cols() != prior.cols()) {
      throw std::invalid_argument("PriorDistances: candidate and prior shapes differ");
    }
    double d = 0.0;
    for (int j = 0; j < overlap.size(); ++j) {
      const int k = overlap.first + j;
      d += w[j] * (c.col(k) - prior.col(k + overlap.shift)).norm();
    }
    out.push_back(d);
  }
  return out;
}

double ChunkDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.cols() == 0) {
    throw std::invalid_argument("ChunkDistance: chunks must have equal, non-empty shapes");
  }
  return (a - b).colwise().norm().mean();
}

int ArgMin(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("ArgMin of nothing");
  return static_cast<int>(std::min_element(values.begin(), values.end()) - values.begin());
}

std::vector<double> ContrastScores(const std::vector<Eigen::MatrixXd>& strong,
                                   const std::vector<Eigen::MatrixXd>& weak, int num_positive,
                                   int num_negative) {
  std::vector<double> scores(strong.size(), 0.0);
  for (size_t i = 0; i < strong.size(); ++i) {
    std::vector<double> to_positive;
    for (size_t j = 0; j < strong.size(); ++j) {
      if (j != i) to_positive.push_back(ChunkDistance(strong[i], strong[j]));
    }
    std::vector<double> to_negative;
    for (const Eigen::MatrixXd& w : weak) to_negative.push_back(ChunkDistance(strong[i], w));
    scores[i] = MeanOfSmallest(to_positive, num_positive) - MeanOfSmallest(to_negative, num_negative);
  }
  return scores;
}

BidChoice SelectBid(const std::vector<Eigen::MatrixXd>& strong,
                    const std::vector<Eigen::MatrixXd>& weak, const Eigen::MatrixXd* prior,
                    const ChunkOverlap& overlap, double decay, int num_modes) {
  if (strong.empty()) throw std::invalid_argument("SelectBid: no strong candidates");
  const int n = static_cast<int>(strong.size());
  std::vector<int> kept_strong(static_cast<size_t>(n));
  std::iota(kept_strong.begin(), kept_strong.end(), 0);
  std::vector<int> kept_weak(weak.size());
  std::iota(kept_weak.begin(), kept_weak.end(), 0);
  std::vector<double> d_prior(static_cast<size_t>(n), 0.0);
  if (prior) {
    const int keep = std::max(1, n / std::max(1, num_modes));
    d_prior = PriorDistances(strong, *prior, overlap, decay);
    kept_strong = SmallestIndices(d_prior, keep);
    if (!weak.empty()) {
      kept_weak = SmallestIndices(PriorDistances(weak, *prior, overlap, decay),
                                  std::max(1, static_cast<int>(weak.size()) / std::max(1, num_modes)));
    }
  }
  const std::vector<Eigen::MatrixXd> s = Pick(strong, kept_strong);
  const std::vector<Eigen::MatrixXd> w = Pick(weak, kept_weak);
  const int k = static_cast<int>(s.size());
  const std::vector<double> contrast = ContrastScores(s, w, k / 2, k / 2);

  BidChoice choice;
  choice.scores.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (int i = 0; i < k; ++i) {
    const int original = kept_strong[static_cast<size_t>(i)];
    choice.scores[static_cast<size_t>(original)] =
        d_prior[static_cast<size_t>(original)] + contrast[static_cast<size_t>(i)];
  }
  choice.index = ArgMin(choice.scores);
  return choice;
}

BidChoice SelectBidFork(const std::vector<Eigen::MatrixXd>& strong,
                        const std::vector<Eigen::MatrixXd>& weak, const Eigen::MatrixXd* prior,
                        const ChunkOverlap& overlap, double decay, int factor) {
  if (strong.empty()) throw std::invalid_argument("SelectBidFork: no strong candidates");
  if (factor < 1) throw std::invalid_argument("SelectBidFork: factor must be >= 1");
  const int n = static_cast<int>(strong.size());
  const int group = n / factor;
  const std::vector<double> contrast =
      ContrastScores(strong, weak, std::max(1, group - 1), std::max(1, group));
  BidChoice choice;
  choice.scores.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  if (prior) {
    const std::vector<double> d_prior = PriorDistances(strong, *prior, overlap, decay);
    for (int i : SmallestIndices(d_prior, std::min(factor, n))) {
      choice.scores[static_cast<size_t>(i)] =
          d_prior[static_cast<size_t>(i)] + contrast[static_cast<size_t>(i)];
    }
  } else {
    choice.scores = contrast;
  }
  choice.index = ArgMin(choice.scores);
  return choice;
}

}  // namespace sgad
