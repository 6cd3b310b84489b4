#include "common/stats/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/check/check.h"

namespace sgad {
namespace {
constexpr double kZ975 = 1.959963984540054;  // the normal 0.975 quantile

template <typename T>
T NearestRank(std::vector<T> values, double q) {
  SGAD_THROW_UNLESS(q >= 0.0 && q <= 1.0,
                    "Quantile: q must lie in [0, 1], got " + std::to_string(q));
  if (values.empty()) return T(0);
  const size_t k = std::min(values.size() - 1,
                            static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

double Quantile(std::vector<double> values, double q) { return NearestRank(std::move(values), q); }

int64_t Quantile(std::vector<int64_t> values, double q) {
  return NearestRank(std::move(values), q);
}

double StudentT975(int dof) {
  if (dof < 1) throw std::invalid_argument("StudentT975: dof " + std::to_string(dof) + " < 1");
  // Exact values where the Cornish-Fisher expansion below is not accurate enough.
  static constexpr double kSmall[] = {12.7062, 4.3027, 3.1824, 2.7764, 2.5706,
                                      2.4469,  2.3646, 2.3060, 2.2622, 2.2281};
  if (dof <= 10) return kSmall[dof - 1];
  // Cornish-Fisher expansion of t in powers of 1/dof around the normal quantile.
  const double z = kZ975, v = dof;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * v) + (5 * z5 + 16 * z3 + 3 * z) / (96 * v * v) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * v * v * v);
}

MeanInterval MeanCi95(const std::vector<double>& values) {
  MeanInterval m;
  const size_t n = values.size();
  if (n == 0) return m;
  double sum = 0.0;
  for (double v : values) sum += v;
  m.mean = sum / static_cast<double>(n);
  if (n < 2) return m;
  double ss = 0.0;
  for (double v : values) ss += (v - m.mean) * (v - m.mean);
  m.stddev = std::sqrt(ss / static_cast<double>(n - 1));
  m.ci95 = StudentT975(static_cast<int>(n - 1)) * m.stddev / std::sqrt(static_cast<double>(n));
  return m;
}

RateInterval WilsonCi95(int successes, int trials) {
  if (successes < 0 || trials < 0 || successes > trials) {
    throw std::invalid_argument("WilsonCi95: " + std::to_string(successes) + " successes of " +
                                std::to_string(trials) + " trials");
  }
  RateInterval r;
  if (trials == 0) return r;
  const double n = trials, p = successes / n, z2 = kZ975 * kZ975;
  const double center = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = kZ975 * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  r.rate = p;
  r.low = std::max(0.0, center - half);
  r.high = std::min(1.0, center + half);
  return r;
}

}  // namespace sgad
