#pragma once

// Exact denoisers of a known Gaussian data distribution N(mu, diag(s^2)), in each
// scheduler's network parameterization, for testing the sampling loops.

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/ddpm.h"
#include "model/edm.h"
#include "model/flow_matching.h"
#include "model/scheduler.h"

namespace sgad::testing {

/// Per-dimension Gaussian data distribution.
struct Gaussian {
  Eigen::VectorXd mu;  ///< mean
  Eigen::VectorXd s;   ///< standard deviation
};

/// E[x0 | x] when x = a x0 + n eps: mu + a s^2 (x - a mu) / (a^2 s^2 + n^2), per column.
inline Eigen::VectorXd PosteriorMean(const Gaussian& g, const Eigen::VectorXd& x, double a, double n) {
  const Eigen::ArrayXd s2 = g.s.array().square();
  return (g.mu.array() + a * s2 * (x.array() - a * g.mu.array()) / (a * a * s2 + n * n)).matrix();
}

/// The network output an ideal model of `g` gives for `scheduler`'s parameterization.
inline ModelFn ExactModel(const Scheduler& scheduler, const Gaussian& g) {
  if (const auto* discrete = dynamic_cast<const DiscreteDiffusionScheduler*>(&scheduler)) {
    const NoiseSchedule sched = discrete->schedule();
    return [g, sched](const Matrix& x, const Vector& level, Matrix* out) {
      out->resize(x.rows(), x.cols());
      for (Eigen::Index b = 0; b < x.cols(); ++b) {
        const double ab = sched.AlphaBar(static_cast<int>(std::lround(level[b])));
        const double a = std::sqrt(ab), n = std::sqrt(1 - ab);
        const Eigen::VectorXd xb = x.col(b).cast<double>();
        out->col(b) = ((xb - a * PosteriorMean(g, xb, a, n)) / n).cast<float>();
      }
    };
  }
  if (const auto* edm_ptr = dynamic_cast<const EdmScheduler*>(&scheduler)) {
    const EdmScheduler& edm = *edm_ptr;
    return [g, &edm](const Matrix& input, const Vector& level, Matrix* out) {
      out->resize(input.rows(), input.cols());
      for (Eigen::Index b = 0; b < input.cols(); ++b) {
        const double sigma = std::exp(level[b] / 25.0);
        const EdmScheduler::Preconditioning p = edm.Precondition(sigma);
        const Eigen::VectorXd x = input.col(b).cast<double>() / p.c_in;
        const Eigen::VectorXd d = PosteriorMean(g, x, 1.0, sigma);
        out->col(b) = ((d - p.c_skip * x) / p.c_out).cast<float>();
      }
    };
  }
  if (dynamic_cast<const FlowMatchingScheduler*>(&scheduler) == nullptr) {
    throw std::invalid_argument("ExactModel: unknown scheduler " + scheduler.name());
  }
  return [g](const Matrix& x, const Vector& level, Matrix* out) {
    out->resize(x.rows(), x.cols());
    for (Eigen::Index b = 0; b < x.cols(); ++b) {
      const double t = level[b] / 100.0;
      const Eigen::VectorXd xb = x.col(b).cast<double>();
      const Eigen::VectorXd x1 = PosteriorMean(g, xb, t, 1 - t);
      const Eigen::VectorXd eps = (xb - t * x1) / (1 - t);
      out->col(b) = (x1 - eps).cast<float>();
    }
  };
}

/// One generator per sample, seeded base, base + 1, ...
inline std::vector<Rng> SeededRngs(int n, uint64_t base = 0) {
  std::vector<Rng> rngs;
  for (int i = 0; i < n; ++i) rngs.emplace_back(base + static_cast<uint64_t>(i));
  return rngs;
}

/// Draws n samples of `scheduler` with the exact model of `g`, seeds 0..n-1.
inline Matrix SampleExact(const Scheduler& scheduler, const Gaussian& g, int n) {
  std::vector<Rng> rngs = SeededRngs(n);
  return scheduler.Sample(ExactModel(scheduler, g), static_cast<int>(g.mu.size()), &rngs);
}

/// Checks sample mean and variance against `g` (tolerances: mean abs, variance relative).
inline bool MatchesGaussian(const Matrix& samples, const Gaussian& g, double mean_tol, double var_rel_tol,
                            std::string* report) {
  const Eigen::MatrixXd x = samples.cast<double>();
  const Eigen::VectorXd mean = x.rowwise().mean();
  const Eigen::VectorXd var = (x.colwise() - mean).array().square().rowwise().sum() / (x.cols() - 1);
  bool ok = true;
  for (Eigen::Index d = 0; d < mean.size(); ++d) {
    const double want_var = g.s[d] * g.s[d];
    ok = ok && std::abs(mean[d] - g.mu[d]) < mean_tol && std::abs(var[d] / want_var - 1) < var_rel_tol;
    *report += "dim " + std::to_string(d) + ": mean " + std::to_string(mean[d]) + " (want " +
               std::to_string(g.mu[d]) + "), var " + std::to_string(var[d]) + " (want " +
               std::to_string(want_var) + ")\n";
  }
  return ok;
}

/// A two-dimensional test Gaussian well inside [-1, 1].
inline Gaussian TestGaussian() {
  Gaussian g;
  g.mu = Eigen::Vector2d(0.3, -0.4);
  g.s = Eigen::Vector2d(0.15, 0.3);
  return g;
}

}  // namespace sgad::testing
