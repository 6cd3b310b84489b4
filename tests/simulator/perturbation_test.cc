#include "simulator/perturbation.h"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

const Eigen::Vector2d kLow(0.0, -1.0);
const Eigen::Vector2d kHigh(512.0, 1.0);

/// Mean, standard deviation and lag-1 autocorrelation of dimension `dim` of the noise.
struct Stats {
  double mean = 0, stddev = 0, lag1 = 0;
};
Stats NoiseStats(ActionNoise& noise, int dim, int n, std::mt19937_64& rng) {
  std::vector<double> x(n);
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) x[i] = noise.Apply(zero, rng)[dim];
  Stats s;
  for (double v : x) s.mean += v / n;
  double var = 0, cov = 0;
  for (int i = 0; i < n; ++i) var += (x[i] - s.mean) * (x[i] - s.mean) / n;
  for (int i = 1; i < n; ++i) cov += (x[i] - s.mean) * (x[i - 1] - s.mean) / (n - 1);
  s.stddev = std::sqrt(var);
  s.lag1 = cov / var;
  return s;
}

TEST_CASE("ActionNoise none leaves actions unchanged", "[perturbation]") {
  ActionNoise noise(ActionNoiseConfig{}, kLow, kHigh);
  std::mt19937_64 rng(1);
  const Eigen::Vector2d a(100.0, 0.5);
  CHECK(noise.Apply(a, rng) == a);
}

TEST_CASE("Gaussian action noise has the configured scale and no memory", "[perturbation]") {
  ActionNoiseConfig config;
  config.type = "gaussian";
  config.sigma = 0.1;
  ActionNoise noise(config, kLow, kHigh);
  std::mt19937_64 rng(7);
  const Stats x = NoiseStats(noise, 0, 20000, rng);
  CHECK(x.mean == Approx(0.0).margin(0.5));
  CHECK(x.stddev == Approx(0.1 * 256.0).epsilon(0.03));  // sigma times the half range
  CHECK(std::abs(x.lag1) < 0.03);
  const Stats y = NoiseStats(noise, 1, 20000, rng);
  CHECK(y.stddev == Approx(0.1).epsilon(0.03));
}

TEST_CASE("Correlated action noise is AR(1) with the configured correlation", "[perturbation]") {
  ActionNoiseConfig config;
  config.type = "correlated";
  config.sigma = 0.2;
  config.correlation = 0.8;
  ActionNoise noise(config, kLow, kHigh);
  std::mt19937_64 rng(11);
  const Stats x = NoiseStats(noise, 0, 40000, rng);
  CHECK(x.stddev == Approx(0.2 * 256.0).epsilon(0.05));
  CHECK(x.lag1 == Approx(0.8).margin(0.02));
}

TEST_CASE("Action noise is reproducible from the seed and validated", "[perturbation]") {
  ActionNoiseConfig config;
  config.type = "correlated";
  config.sigma = 0.3;
  ActionNoise a(config, kLow, kHigh), b(config, kLow, kHigh);
  std::mt19937_64 ra(5), rb(5);
  for (int i = 0; i < 10; ++i) {
    CHECK(a.Apply(Eigen::Vector2d(1, 0), ra) == b.Apply(Eigen::Vector2d(1, 0), rb));
  }
  CHECK_THROWS(a.Apply(Eigen::Vector3d::Zero(), ra));
  config.type = "uniform";
  CHECK_THROWS_AS(ActionNoise(config, kLow, kHigh), ConfigError);
  CHECK_THROWS(ActionNoise(ActionNoiseConfig{}, kHigh, kLow));
}

TEST_CASE("DriftConfig is active only with a target and a velocity", "[perturbation]") {
  DriftConfig d;
  CHECK_FALSE(d.Active());
  d.target = "goal";
  CHECK_FALSE(d.Active());
  d.velocity_y = 1.0;
  CHECK(d.Active());
  const DriftConfig parsed = ParseConfig<DriftConfig>("target: block\nvelocity_x: 1.5\n");
  CHECK(parsed.target == "block");
  CHECK(parsed.velocity_x == 1.5);
  CHECK_THROWS_AS(ParseConfig<DriftConfig>("speed: 1\n"), ConfigError);
}

}  // namespace
}  // namespace sgad
