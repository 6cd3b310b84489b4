// Behaviour every scheduler shares: the step hook, warm starts and option checks.

#include "model/scheduler.h"

#include <catch2/catch.hpp>

#include "tests/support/exact_models.h"

namespace sgad {
namespace {

const std::vector<std::string> kTypes = {"ddpm", "ddim", "edm", "flow"};

std::vector<Rng> Rngs(int n) { return testing::SeededRngs(n); }

/// The default-configured scheduler of `type`.
std::unique_ptr<Scheduler> MakeOfType(const std::string& type) {
  SchedulerConfig c;
  c.type = type;
  return MakeScheduler(c);
}

/// Overrides every prediction with the one whose x0 is `target` (using the context's
/// scales), and records the calls.
class SteerHook : public StepHook {
 public:
  explicit SteerHook(float target) : target_(target) {}
  void OnPrediction(StepContext& ctx) override {
    const Matrix& x = *ctx.sample;
    const Matrix x0 = Matrix::Constant(x.rows(), x.cols(), target_);
    const float a = static_cast<float>(ctx.signal_scale), n = static_cast<float>(ctx.noise_scale);
    switch (ctx.kind) {
      case Prediction::kEpsilon: *ctx.prediction = (x - a * x0) / n; break;
      case Prediction::kSample: *ctx.prediction = x0; break;
      case Prediction::kVelocity: *ctx.prediction = x0 - (x - a * x0) / n; break;
    }
    ++predictions;
    stages += ctx.stage;
  }
  void OnStepEnd(StepContext& ctx) override {
    steps.push_back(ctx.step);
  }
  int predictions = 0;
  int stages = 0;
  std::vector<int> steps;

 private:
  float target_;
};

TEST_CASE("The step hook sees every evaluation and can steer each scheduler") {
  for (const std::string& type : kTypes) {
    SECTION(type) {
      const auto s = MakeOfType(type);
      const ModelFn model = testing::ExactModel(*s, testing::TestGaussian());
      SteerHook hook(0.25f);
      std::vector<Rng> rngs = Rngs(16);
      const Matrix x = s->Sample(model, 2, &rngs, {}, &hook);
      CHECK(hook.predictions == s->evaluations());
      CHECK(static_cast<int>(hook.steps.size()) == s->num_steps());
      CHECK(hook.steps.back() == s->num_steps() - 1);
      CHECK(hook.stages == s->evaluations() - s->num_steps());  // Heun's correctors
      // Steered to x0 = 0.25 everywhere, the sample ends there.
      CHECK((x.array() - 0.25f).abs().maxCoeff() < 2e-3f);
    }
  }
}

TEST_CASE("Sampling can warm-start from a given sample at a later step") {
  for (const std::string& type : kTypes) {
    SECTION(type) {
      const auto s = MakeOfType(type);
      const testing::Gaussian g = testing::TestGaussian();
      const ModelFn model = testing::ExactModel(*s, g);
      const Matrix prior = Matrix::Constant(2, 500, -0.1f);
      SampleOptions opts;
      opts.initial = &prior;
      opts.noise_initial = true;
      opts.first_step = s->num_steps() - 2;
      std::vector<Rng> rngs = Rngs(500);
      const Matrix warm = s->Sample(model, 2, &rngs, opts);
      // Starting late from the noised prior keeps the samples nearer to it (dim 0: prior
      // -0.1, data mean 0.3) than a cold start, which lands around the data mean.
      const float warm_mean = warm.row(0).mean();
      std::vector<Rng> cold_rngs = Rngs(500);
      const float cold_mean = s->Sample(model, 2, &cold_rngs).row(0).mean();
      INFO("warm " << warm_mean << " cold " << cold_mean);
      CHECK(warm_mean < cold_mean - 0.08f);
      CHECK(warm_mean > -0.15f);
      CHECK(std::abs(cold_mean - 0.3f) < 0.05f);
    }
  }
}

TEST_CASE("Sample options are checked") {
  SchedulerConfig c;
  const auto s = MakeScheduler(c);
  const ModelFn model = testing::ExactModel(*s, testing::TestGaussian());
  std::vector<Rng> rngs = Rngs(4);
  SampleOptions late;
  late.first_step = 3;
  CHECK_THROWS_AS(s->Sample(model, 2, &rngs, late), std::invalid_argument);
  const Matrix wrong = Matrix::Zero(2, 3);
  SampleOptions bad;
  bad.initial = &wrong;
  CHECK_THROWS_AS(s->Sample(model, 2, &rngs, bad), std::invalid_argument);
  bad.first_step = 100;
  CHECK_THROWS_AS(s->Sample(model, 2, &rngs, bad), std::invalid_argument);
  // Initial sample used as is: with first_step at the last step DDPM does one update.
  const Matrix init = Matrix::Constant(2, 4, 0.3f);
  SampleOptions asis;
  asis.initial = &init;
  asis.first_step = 99;
  const Matrix x = s->Sample(model, 2, &rngs, asis);
  CHECK(x.allFinite());
}

TEST_CASE("Per-sample generators make a column independent of its batch") {
  for (const std::string& type : kTypes) {
    SECTION(type) {
      const auto s = MakeOfType(type);
      const ModelFn model = testing::ExactModel(*s, testing::TestGaussian());
      std::vector<Rng> big = Rngs(8);
      const Matrix all = s->Sample(model, 2, &big);
      std::vector<Rng> one{Rng(5)};
      const Matrix single = s->Sample(model, 2, &one);
      CHECK((single.col(0) - all.col(5)).cwiseAbs().maxCoeff() < 1e-5f);
    }
  }
}

}  // namespace
}  // namespace sgad
