#include "service/samplers/guidance.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

// One action dimension, H = 4, To = 2, h = 1: the overlap is new indices 1..2, matched
// with prior indices 2..3.
constexpr int kH = 4;

GuidanceTarget Target() {
  GuidanceTarget t;
  t.active = true;
  t.overlap = ChunkOverlap::Of(kH, 2, 1);
  t.prior = Eigen::VectorXf(kH);
  t.prior << 9, 9, 1, 1;  // indices 2 and 3 are the ones compared
  return t;
}

GuidanceSettings Config(double beta, bool squared = true, const std::string& form = "proximal") {
  GuidanceSettings c;
  c.beta = beta;
  c.squared_norm = squared;
  c.guidance_form = form;
  return c;
}

StepContext Context(Matrix* sample, Matrix* prediction, Prediction kind, double signal,
                    double noise, int step = 0, int num_steps = 10) {
  StepContext ctx;
  ctx.step = step;
  ctx.num_steps = num_steps;
  ctx.kind = kind;
  ctx.signal_scale = signal;
  ctx.noise_scale = noise;
  ctx.sample = sample;
  ctx.prediction = prediction;
  return ctx;
}

}  // namespace

TEST_CASE("the proximal step solves the guided denoising problem exactly", "[samplers]") {
  // x0_hat = 0 on the overlap; lambda = beta * noise / signal = 1. With w = (1, 0.5):
  // y_k = (x + 2 lambda w p) / (1 + 2 lambda w)  =>  2/3 and 1/2.
  SelfGuidance g(Config(1.0), 1, {Target()});
  Matrix x = Matrix::Zero(kH, 1);
  Matrix d = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &d, Prediction::kSample, 1.0, 1.0);
  g.OnPrediction(ctx);
  CHECK(d(0, 0) == 0.0f);
  CHECK(d(1, 0) == Approx(2.0 / 3.0));
  CHECK(d(2, 0) == Approx(0.5));
  CHECK(d(3, 0) == 0.0f);
  CHECK(g.guided_evaluations() == 1);
}

TEST_CASE("an epsilon prediction is guided through the x0 it implies", "[samplers]") {
  SelfGuidance g(Config(2.0), 1, {Target()});
  const double s = 0.8, n = 0.6;
  Matrix x(kH, 1);
  x << 0.5, -0.2, 0.3, 0.1;
  Matrix eps(kH, 1);
  eps << 0.1, 0.2, -0.3, 0.4;
  const Matrix x0_before = (x - n * eps) / s;
  StepContext ctx = Context(&x, &eps, Prediction::kEpsilon, s, n);
  g.OnPrediction(ctx);
  const Matrix x0_after = (x - n * eps) / s;
  const double lambda = 2.0 * n / s;
  CHECK(x0_after(0, 0) == Approx(x0_before(0, 0)));
  CHECK(x0_after(1, 0) == Approx((x0_before(1, 0) + 2 * lambda * 1.0) / (1 + 2 * lambda)));
  CHECK(x0_after(2, 0) == Approx((x0_before(2, 0) + 2 * lambda * 0.5) / (1 + 2 * lambda * 0.5)));
  CHECK(x0_after(3, 0) == Approx(x0_before(3, 0)));
}

TEST_CASE("a velocity prediction is guided through x0 = x + noise * v", "[samplers]") {
  SelfGuidance g(Config(1e9), 1, {Target()});
  Matrix x(kH, 1);
  x << 0.5, -0.2, 0.3, 0.1;
  Matrix v = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &v, Prediction::kVelocity, 0.5, 0.5);
  g.OnPrediction(ctx);
  const Matrix x0 = x + 0.5 * v;
  CHECK(x0(1, 0) == Approx(1.0).margin(1e-5));
  CHECK(x0(2, 0) == Approx(1.0).margin(1e-5));
  CHECK(v(0, 0) == 0.0f);
}

TEST_CASE("the unsquared norm soft-thresholds toward the prior", "[samplers]") {
  // |x - p| = 1 at both indices; lambda w = 0.25 and 0.125 shrink the gap by those amounts.
  SelfGuidance g(Config(0.25, false), 1, {Target()});
  Matrix x = Matrix::Zero(kH, 1);
  Matrix d = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &d, Prediction::kSample, 1.0, 1.0);
  g.OnPrediction(ctx);
  CHECK(d(1, 0) == Approx(0.25));
  CHECK(d(2, 0) == Approx(0.125));
  // A larger step snaps to the prior instead of overshooting.
  SelfGuidance big(Config(10.0, false), 1, {Target()});
  Matrix d2 = Matrix::Zero(kH, 1);
  StepContext ctx2 = Context(&x, &d2, Prediction::kSample, 1.0, 1.0);
  big.OnPrediction(ctx2);
  CHECK(d2(1, 0) == Approx(1.0));
  CHECK(d2(2, 0) == Approx(1.0));
}

TEST_CASE("the reference form adds beta * dL/dx_t to epsilon", "[samplers]") {
  SelfGuidance g(Config(3.0, true, "reference"), 1, {Target()});
  Matrix x(kH, 1);
  x << 0.5, -0.2, 0.3, 0.1;
  Matrix eps = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &eps, Prediction::kEpsilon, 0.8, 0.6);
  g.OnPrediction(ctx);
  CHECK(eps(0, 0) == 0.0f);
  CHECK(eps(1, 0) == Approx(3.0 * 2 * 1.0 * (-0.2 - 1.0)));
  CHECK(eps(2, 0) == Approx(3.0 * 2 * 0.5 * (0.3 - 1.0)));
  CHECK(eps(3, 0) == 0.0f);
}

TEST_CASE("the reference form for flow matching steps the integrated sample", "[samplers]") {
  SelfGuidance g(Config(0.1, true, "reference"), 1, {Target()});
  Matrix x = Matrix::Zero(kH, 1);
  Matrix v = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &v, Prediction::kVelocity, 0.5, 0.5);
  g.OnPrediction(ctx);
  CHECK(v.isZero());
  g.OnStepEnd(ctx);
  CHECK(x(1, 0) == Approx(0.1 * 2 * 1.0));
  CHECK(x(2, 0) == Approx(0.1 * 2 * 0.5));
}

TEST_CASE("no prior, unguided steps or beta = 0 leave predictions alone", "[samplers]") {
  GuidanceTarget inactive;
  SelfGuidance none(Config(5.0), 1, {inactive});
  Matrix x = Matrix::Ones(kH, 1);
  Matrix d = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &d, Prediction::kSample, 1.0, 1.0);
  none.OnPrediction(ctx);
  CHECK(d.isZero());
  CHECK(none.guided_evaluations() == 0);

  GuidanceSettings late = Config(5.0);
  late.guidance_start = 0.5;
  SelfGuidance partial(late, 1, {Target()});
  StepContext early = Context(&x, &d, Prediction::kSample, 1.0, 1.0, 2, 10);
  partial.OnPrediction(early);
  CHECK(d.isZero());
  StepContext after = Context(&x, &d, Prediction::kSample, 1.0, 1.0, 5, 10);
  partial.OnPrediction(after);
  CHECK_FALSE(d.isZero());

  SelfGuidance zero(Config(0.0), 1, {Target()});
  Matrix d3 = Matrix::Zero(kH, 1);
  StepContext c3 = Context(&x, &d3, Prediction::kSample, 1.0, 1.0);
  zero.OnPrediction(c3);
  CHECK(d3.isZero());
}

TEST_CASE("the loss is the weighted squared distance on the overlap", "[samplers]") {
  SelfGuidance g(Config(1.0), 1, {Target()});
  Eigen::VectorXf x(kH);
  x << 100, 0, 0, 100;
  CHECK(g.Loss(x, 0) == Approx(1.0 * 1 + 0.5 * 1));
  SelfGuidance u(Config(1.0, false), 1, {Target()});
  x << 0, 3, 1, 0;
  CHECK(u.Loss(x, 0) == Approx(2.0));
}

}  // namespace sgad
