// The property Self-GAD relies on: each scheduler, trained on 2-D data with two
// well-separated modes in a 30/70 ratio, samples near a mode and keeps the ratio.

#include <catch2/catch.hpp>

#include "tests/support/test_policies.h"

namespace sgad {
namespace {

const Eigen::Vector2f kModeA(-0.5f, -0.5f);  // 30%
const Eigen::Vector2f kModeB(0.5f, 0.5f);    // 70%
constexpr float kModeStd = 0.04f;

/// n draws of the mixture, one per column.
Matrix DrawMixture(int n, Rng& rng) {
  Matrix x(2, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2f& mode = rng.Uniform() < 0.3 ? kModeA : kModeB;
    for (int d = 0; d < 2; ++d) x(d, i) = mode[d] + kModeStd * static_cast<float>(rng.Normal());
  }
  return x;
}

struct ToyResult {
  double near_mode = 0;   // share of samples within 0.2 (5 mode std) of a mode centre
  double mean_error = 0;  // mean distance to the nearest mode centre
  double share_b = 0;     // share of samples nearer to mode B
};

ToyResult TrainAndSample(const std::string& scheduler) {
  // A constant observation: the distribution is unconditional.
  testing::ToyPolicySpec spec;
  spec.scheduler = scheduler;
  spec.action_dim = 2;
  const Policy policy = testing::TrainToyPolicy(spec, DrawMixture);

  const int n = 2000;
  std::vector<uint64_t> seeds(n);
  for (int i = 0; i < n; ++i) seeds[static_cast<size_t>(i)] = static_cast<uint64_t>(1000 + i);
  const Matrix samples = policy.SampleNormalized(Matrix::Zero(1, n), seeds);
  ToyResult r;
  for (int i = 0; i < n; ++i) {
    const float da = (samples.col(i) - kModeA).norm(), db = (samples.col(i) - kModeB).norm();
    r.near_mode += std::min(da, db) < 0.2f ? 1.0 / n : 0.0;
    r.mean_error += std::min(da, db) / n;
    r.share_b += db < da ? 1.0 / n : 0.0;
  }
  return r;
}

void CheckToy(const std::string& type) {
  const ToyResult r = TrainAndSample(type);
  INFO(type << ": near a mode " << r.near_mode << ", mean error " << r.mean_error
            << ", share of the 70% mode " << r.share_b);
  CHECK(r.near_mode > 0.95);
  CHECK(r.mean_error < 0.1);
  CHECK(std::abs(r.share_b - 0.7) < 0.1);
}

TEST_CASE("DDPM learns a 30/70 bimodal distribution") { CheckToy("ddpm"); }
TEST_CASE("DDIM samples a DDPM-trained 30/70 bimodal distribution") { CheckToy("ddim"); }
TEST_CASE("EDM learns a 30/70 bimodal distribution") { CheckToy("edm"); }
TEST_CASE("Flow matching learns a 30/70 bimodal distribution") { CheckToy("flow"); }

}  // namespace
}  // namespace sgad
