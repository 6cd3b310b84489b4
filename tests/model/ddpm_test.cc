// DDPM and DDIM maths: the noise schedule, determinism, DDIM(eta=1, K=T) == DDPM, and
// sampling an exactly known Gaussian.

#include "model/ddpm.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "tests/support/exact_models.h"

namespace sgad {
namespace {

using testing::ExactModel;
using testing::Gaussian;
using testing::TestGaussian;
const auto Rngs = testing::SeededRngs;

TEST_CASE("squaredcos_cap_v2 alpha-bar matches the closed form") {
  const NoiseSchedule s = NoiseSchedule::Make(DiffusionConfig{});
  REQUIRE(s.size() == 100);
  const auto f = [](double t) {
    const double c = std::cos((t / 100.0 + 0.008) / 1.008 * M_PI / 2);
    return c * c;
  };
  // alpha_bar_t = f(t+1) / f(0) as long as no beta is capped (all but the last step).
  for (int t = 0; t < 99; ++t) {
    CHECK(s.AlphaBar(t) == Approx(f(t + 1) / f(0)).epsilon(1e-10));
    CHECK(s.betas[static_cast<size_t>(t)] < 0.999);
  }
  CHECK(s.betas[99] == 0.999);  // 1 - f(100)/f(99) = 1, capped
  CHECK(s.AlphaBar(99) == Approx(f(99) / f(0) * 0.001).epsilon(1e-10));
  CHECK(s.AlphaBar(-1) == 1.0);
}

TEST_CASE("linear beta schedule") {
  DiffusionConfig c;
  c.beta_schedule = "linear";
  c.num_train_steps = 10;
  const NoiseSchedule s = NoiseSchedule::Make(c);
  CHECK(s.betas.front() == Approx(1e-4));
  CHECK(s.betas.back() == Approx(0.02));
  CHECK(s.AlphaBar(9) == Approx(s.AlphaBar(8) * (1 - 0.02)));
}

TEST_CASE("DDPM training batch noises x0 as sqrt(abar) x0 + sqrt(1-abar) eps") {
  DdpmScheduler ddpm{DiffusionConfig{}};
  Rng rng(3);
  const Matrix x0 = Matrix::Constant(4, 2000, 0.5f);
  TrainingBatch batch;
  ddpm.MakeTrainingBatch(x0, rng, &batch);
  double mean_t = 0;
  for (Eigen::Index b = 0; b < 2000; ++b) {
    const int t = static_cast<int>(batch.level[b]);
    REQUIRE(t >= 0);
    REQUIRE(t < 100);
    mean_t += t / 2000.0;
    const double ab = ddpm.schedule().AlphaBar(t);
    const Vector expected = static_cast<float>(std::sqrt(ab)) * x0.col(b) +
                            static_cast<float>(std::sqrt(1 - ab)) * batch.target.col(b);
    REQUIRE((batch.input.col(b) - expected).cwiseAbs().maxCoeff() < 1e-6f);
  }
  CHECK(mean_t == Approx(49.5).margin(2.0));
  CHECK(std::abs(batch.target.mean()) < 0.05);
  CHECK(batch.weight.minCoeff() == 1.0f);
}

TEST_CASE("DDIM timesteps use the leading spacing") {
  DiffusionConfig c;
  c.ddim_steps = 10;
  DdimScheduler ddim(c);
  CHECK(ddim.timesteps() == std::vector<int>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0});
  c.ddim_steps = 101;
  CHECK_THROWS_AS(DdimScheduler(c), std::invalid_argument);
}

TEST_CASE("DDIM with eta = 0 is deterministic given the initial sample") {
  DiffusionConfig c;
  c.ddim_eta = 0.0;
  DdimScheduler ddim(c);
  const Gaussian g = TestGaussian();
  const ModelFn model = ExactModel(ddim, g);
  std::vector<Rng> init_rngs = Rngs(64, 0);
  const Matrix init = NormalDraws(2, &init_rngs);
  SampleOptions opts;
  opts.initial = &init;
  std::vector<Rng> a = Rngs(64, 100), b = Rngs(64, 900);
  const Matrix xa = ddim.Sample(model, 2, &a, opts), xb = ddim.Sample(model, 2, &b, opts);
  CHECK(xa == xb);
  // Whereas DDPM with the same initial sample depends on its per-step draws.
  DdpmScheduler ddpm(c);
  std::vector<Rng> pa = Rngs(64, 100), pb = Rngs(64, 900);
  CHECK((ddpm.Sample(model, 2, &pa, opts) - ddpm.Sample(model, 2, &pb, opts)).cwiseAbs().maxCoeff() > 1e-3f);
}

TEST_CASE("DDIM with eta = 1 and K = T reproduces DDPM (fixed_small) given the same draws") {
  DiffusionConfig c;
  c.ddim_eta = 1.0;
  c.ddim_steps = c.num_train_steps;
  DdimScheduler ddim(c);
  DdpmScheduler ddpm(c);
  REQUIRE(ddim.timesteps() == ddpm.timesteps());
  for (int t = 99; t >= 0; --t) {
    const auto a = ddim.StepCoefficients(t, t - 1), b = ddpm.StepCoefficients(t, t - 1);
    CHECK(a.x0 == Approx(b.x0).epsilon(1e-9).margin(1e-12));
    CHECK(a.xt == Approx(b.xt).epsilon(1e-9).margin(1e-12));
    CHECK(a.std == Approx(b.std).epsilon(1e-9).margin(1e-12));
  }
  // A non-trivial model (not the exact denoiser) so clipping and all paths are exercised.
  const ModelFn model = [](const Matrix& x, const Vector& level, Matrix* out) {
    *out = (x.array() * 0.8f + 0.1f * (level.transpose().replicate(x.rows(), 1).array() / 100.0f).sin())
               .matrix();
  };
  std::vector<Rng> a = Rngs(200, 7), b = Rngs(200, 7);
  const Matrix xa = ddim.Sample(model, 3, &a), xb = ddpm.Sample(model, 3, &b);
  CHECK((xa - xb).cwiseAbs().maxCoeff() < 1e-5f);
  CHECK(xa.cwiseAbs().maxCoeff() > 0.1f);
}

TEST_CASE("DDPM and DDIM sample an exactly known Gaussian") {
  // Both are first-order discretizations: with T = 100 the fixed_small variance alone
  // leaves the sample variance ~17% low for this narrow Gaussian (an O(1/T) bias, which
  // the recursion V_{t-1} = (c_x0 k_t + c_xt)^2 V_t + std_t^2 confirms), so the check
  // runs at T = 1000, where the bias is a few percent.
  const Gaussian g = TestGaussian();
  for (const std::string type : {"ddpm", "ddim"}) {
    SECTION(type) {
      SchedulerConfig sc;
      sc.type = type;
      sc.diffusion.num_train_steps = 1000;
      sc.diffusion.ddim_steps = 200;
      const auto s = MakeScheduler(sc);
      std::string report;
      const bool ok = testing::MatchesGaussian(testing::SampleExact(*s, g, 10000), g, 0.01, 0.08, &report);
      INFO(report);
      CHECK(ok);
    }
  }
}

}  // namespace
}  // namespace sgad
