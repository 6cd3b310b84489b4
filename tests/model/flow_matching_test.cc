// Flow matching: training pairs on the linear path and Euler sampling of a known Gaussian.

#include "model/flow_matching.h"

#include <catch2/catch.hpp>

#include "tests/support/exact_models.h"
#include "tests/support/gradcheck.h"

namespace sgad {
namespace {

TEST_CASE("Flow matching training pairs lie on the linear path with velocity x1 - eps") {
  FlowMatchingScheduler fm{FlowConfig{}};
  Rng rng(2);
  const Matrix x1 = testing::RandomMatrix(3, 1000, rng, 0.5).cast<float>();
  TrainingBatch batch;
  fm.MakeTrainingBatch(x1, rng, &batch);
  double mean_t = 0;
  for (Eigen::Index b = 0; b < 1000; ++b) {
    const float t = batch.level[b] / 100.0f;
    REQUIRE(t >= 0.0f);
    REQUIRE(t < 1.0f);
    mean_t += t / 1000.0;
    const Vector eps = x1.col(b) - batch.target.col(b);
    REQUIRE((t * x1.col(b) + (1 - t) * eps - batch.input.col(b)).cwiseAbs().maxCoeff() < 1e-5f);
  }
  CHECK(mean_t == Approx(0.5).margin(0.03));
}

TEST_CASE("Flow matching Euler sampling reproduces an exactly known Gaussian") {
  const testing::Gaussian g = testing::TestGaussian();
  FlowConfig c;
  c.num_steps = 400;  // first-order Euler: the variance bias is ~3% here, ~30% at 10 steps
  FlowMatchingScheduler fm(c);
  std::string report;
  const bool ok = testing::MatchesGaussian(testing::SampleExact(fm, g, 10000), g, 0.01, 0.06, &report);
  INFO(report);
  CHECK(ok);
}

}  // namespace
}  // namespace sgad
