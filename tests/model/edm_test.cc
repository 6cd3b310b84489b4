// EDM: Karras sigmas, preconditioning, and the PF-ODE solvers on an exactly known Gaussian.

#include "model/edm.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "tests/support/exact_models.h"
#include "tests/support/gradcheck.h"

namespace sgad {
namespace {

TEST_CASE("EDM sigma schedule runs from sigma_max to sigma_min, then 0") {
  EdmConfig c;
  EdmScheduler edm(c);
  const auto& s = edm.sigmas();
  REQUIRE(s.size() == 19);
  CHECK(s.front() == Approx(80.0));
  CHECK(s[17] == Approx(0.002));
  CHECK(s.back() == 0.0);
  for (size_t i = 1; i < s.size(); ++i) CHECK(s[i] < s[i - 1]);
  const double mid = std::pow(std::pow(80.0, 1 / 7.0) + 0.5 * (std::pow(0.002, 1 / 7.0) - std::pow(80.0, 1 / 7.0)), 7.0);
  EdmConfig odd = c;
  odd.num_steps = 3;
  CHECK(EdmScheduler(odd).sigmas()[1] == Approx(mid));
  CHECK(edm.evaluations() == 35);
}

TEST_CASE("EDM preconditioning is Karras et al.'s and the training target reconstructs x0") {
  EdmScheduler edm{EdmConfig{}};
  const auto p = edm.Precondition(0.5);
  CHECK(p.c_skip == Approx(0.5));
  CHECK(p.c_out == Approx(0.25 / std::sqrt(0.5)));
  CHECK(p.c_in == Approx(1 / std::sqrt(0.5)));
  CHECK(p.level == Approx(25 * std::log(0.5)));
  Rng rng(4);
  const Matrix x0 = testing::RandomMatrix(3, 500, rng, 0.5).cast<float>();
  TrainingBatch batch;
  edm.MakeTrainingBatch(x0, rng, &batch);
  double mean_log_sigma = 0;
  for (Eigen::Index b = 0; b < 500; ++b) {
    const double sigma = std::exp(batch.level[b] / 25.0);
    mean_log_sigma += std::log(sigma) / 500;
    const auto q = edm.Precondition(sigma);
    const Vector x = batch.input.col(b) / static_cast<float>(q.c_in);
    // D = c_skip x + c_out target must equal x0.
    const Vector d = static_cast<float>(q.c_skip) * x + static_cast<float>(q.c_out) * batch.target.col(b);
    REQUIRE((d - x0.col(b)).cwiseAbs().maxCoeff() < 2e-3f);
  }
  CHECK(mean_log_sigma == Approx(-1.2).margin(0.15));
}

TEST_CASE("EDM Heun and Euler PF-ODE reproduce an exactly known Gaussian") {
  const testing::Gaussian g = testing::TestGaussian();
  EdmConfig c;
  // Step counts where the discretization error of the variance is below ~3% for this
  // narrow Gaussian (Heun converges at second order, Euler at first).
  SECTION("heun, 40 steps") {
    c.solver = "heun";
    c.num_steps = 40;
  }
  SECTION("euler, 300 steps") {
    c.solver = "euler";
    c.num_steps = 300;
  }
  EdmScheduler edm(c);
  std::string report;
  const bool ok = testing::MatchesGaussian(testing::SampleExact(edm, g, 10000), g, 0.01, 0.06, &report);
  INFO(c.solver << "\n" << report);
  CHECK(ok);
}

}  // namespace
}  // namespace sgad
