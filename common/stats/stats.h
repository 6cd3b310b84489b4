#pragma once

// Summary statistics of repeated trials (rollout episodes, demo attempts): the mean
// with a Student-t 95% interval, a success rate with a Wilson score interval, and
// quantiles of measured values (latencies). Pure functions, thread-safe.

#include <cstdint>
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

/// The q-quantile of `values` by nearest rank: the element of 0-based rank
/// floor(q * (n - 1) + 0.5) in ascending order (q = 0.5: the median, upper one of an even
/// count's middle pair). 0 for no values. Throws std::invalid_argument unless 0 <= q <= 1.
double Quantile(std::vector<double> values, double q);
/// The same for integers (e.g. latencies in microseconds); 0 for no values.
int64_t Quantile(std::vector<int64_t> values, double q);

}  // namespace sgad
