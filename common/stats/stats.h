#pragma once

// Summary statistics of repeated trials (rollout episodes, demo attempts): the mean
// with a Student-t 95% interval, and a success rate with a Wilson score interval.
// Pure functions, thread-safe.

#include <vector>

namespace sgad {

/// A mean and the half-width of its two-sided 95% confidence interval.
struct MeanInterval {
  double mean = 0.0;     ///< sample mean (0 for no samples)
  double stddev = 0.0;   ///< sample standard deviation, n-1 in the denominator (0 if n < 2)
  double ci95 = 0.0;     ///< half-width t_{0.975,n-1} * stddev / sqrt(n) (0 if n < 2)
};

/// A rate with its two-sided 95% Wilson score interval.
struct RateInterval {
  double rate = 0.0;  ///< successes / trials (0 for no trials)
  double low = 0.0;   ///< lower end of the interval, in [0, 1]
  double high = 0.0;  ///< upper end of the interval, in [0, 1]
};

/// The 0.975 quantile of Student's t distribution with `dof` >= 1 degrees of freedom,
/// to 3 decimals (tabulated up to 10, a Cornish-Fisher expansion above). Throws
/// std::invalid_argument for dof < 1.
double StudentT975(int dof);

/// Mean and t-based 95% interval of `values`.
MeanInterval MeanCi95(const std::vector<double>& values);

/// Success rate and 95% Wilson interval of `successes` out of `trials`. Throws
/// std::invalid_argument unless 0 <= successes <= trials.
RateInterval WilsonCi95(int successes, int trials);

}  // namespace sgad
