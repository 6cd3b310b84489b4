#include "service/samplers/guidance.h"

#include <cmath>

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

/// Per-sample beta on the aligned overlap (this project's conventions).
GuidanceSettings Config(double beta, bool squared = true, const std::string& form = "proximal") {
  GuidanceSettings c;
  c.beta = beta;
  c.beta_scale = "per_sample";
  c.guidance_overlap = "aligned";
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

TEST_CASE("the reference form for flow matching takes a proximal step of dt * beta", "[samplers]") {
  // 10 Euler steps (dt = 0.1), beta 5: lambda = 0.5; squared norm, w = (1, 0.5):
  // y = (x + 2 lambda w p) / (1 + 2 lambda w) from x = 0 toward p = 1.
  SelfGuidance g(Config(5.0, true, "reference"), 1, {Target()});
  Matrix x = Matrix::Zero(kH, 1);
  Matrix v = Matrix::Zero(kH, 1);
  StepContext ctx = Context(&x, &v, Prediction::kVelocity, 0.5, 0.5, 0, 10);
  g.OnPrediction(ctx);
  CHECK(v.isZero());
  g.OnStepEnd(ctx);
  CHECK(x(0, 0) == 0.0f);
  CHECK(x(1, 0) == Approx(1.0 / 2.0));
  CHECK(x(2, 0) == Approx(0.5 / 1.5));
  CHECK(x(3, 0) == 0.0f);
}

TEST_CASE("flow guidance converges to the prior without overshoot for any beta, and beta 0 "
          "leaves the sample alone", "[samplers]") {
  const int steps = 10;
  for (const bool squared : {true, false}) {
    for (const double beta : {0.0, 1.0, 40.0, 1e4}) {
      SelfGuidance g(Config(beta, squared, "reference"), 1, {Target()});
      Matrix x(kH, 1);
      x << 0.3, -2.0, 3.0, 0.7;  // prior 1 at both compared indices: one below, one above
      const Matrix start = x;
      Matrix v = Matrix::Zero(kH, 1);  // no flow: only the guidance moves the sample
      double gap1 = std::abs(x(1, 0) - 1.0), gap2 = std::abs(x(2, 0) - 1.0);
      for (int i = 0; i < steps; ++i) {
        StepContext ctx = Context(&x, &v, Prediction::kVelocity, 0.1 * i, 1 - 0.1 * i, i, steps);
        g.OnStepEnd(ctx);
        INFO("squared " << squared << " beta " << beta << " step " << i);
        CHECK(x(1, 0) <= 1.0f);  // never crosses the prior
        CHECK(x(2, 0) >= 1.0f);
        CHECK(std::abs(x(1, 0) - 1.0) <= gap1 + 1e-7);  // never moves away
        CHECK(std::abs(x(2, 0) - 1.0) <= gap2 + 1e-7);
        gap1 = std::abs(x(1, 0) - 1.0);
        gap2 = std::abs(x(2, 0) - 1.0);
        CHECK(x(0, 0) == start(0, 0));
        CHECK(x(3, 0) == start(3, 0));
      }
      INFO("squared " << squared << " beta " << beta);
      if (beta == 0.0) {
        CHECK(x == start);
      } else if (beta >= 40.0) {
        CHECK(gap1 < 1e-3);  // a large beta reaches the prior
        CHECK(gap2 < 0.2);   // (index 2 has weight 0.5)
      } else {
        CHECK(gap1 < 3.0);  // a small beta moves part of the way
        CHECK(gap1 > 0.0);
      }
    }
  }
}

// The reference code's guidance block, written out for one sample: prior_shifted[j] =
// prior[min(j + h, H-1)]; for i = 0 .. H-3, u_i = (x_i - prior_shifted[i+1]) / |...|;
// loss = mean over the B*N batch of sum_i (0.5^i / S) |x_i - prior_shifted[i+1]|, with
// S = sum_{i<H-2} 0.5^i; eps += G * dloss/dx. Per sample: eps_i += G/(B N S) 0.5^i u_i.
TEST_CASE("selfgad's defaults take the reference code's per-sample step", "[samplers]") {
  constexpr int A = 2, H = 6, To = 2;
  const double G = 4000.0;
  const int batch = 101 * 4;  // B environments x N samples
  for (const int h : {1, 3}) {
    GuidanceTarget t;
    t.active = true;
    t.overlap = ChunkOverlap::Of(H, To, h);
    t.prior = Eigen::VectorXf(A * H);
    Eigen::VectorXf x(A * H), eps0(A * H);
    for (int i = 0; i < A * H; ++i) {
      t.prior[i] = 0.1f * static_cast<float>(i) - 0.4f;
      x[i] = 0.37f * std::sin(static_cast<float>(i));
      eps0[i] = 0.05f * static_cast<float>(i % 3);
    }
    // The reference, by its formula.
    double S = 0.0;
    for (int i = 0; i < H - 2; ++i) S += std::pow(0.5, i);
    Eigen::VectorXd expected = eps0.cast<double>();
    for (int i = 0; i < H - 2; ++i) {
      const int j = std::min(i + 1 + h, H - 1);  // prior_shifted[i+1]
      const Eigen::VectorXd d = (x.segment(i * A, A) - t.prior.segment(j * A, A)).cast<double>();
      expected.segment(i * A, A) += G / (batch * S) * std::pow(0.5, i) * d / d.norm();
    }
    // Ours: SelfGadSettings' defaults with the batch size set.
    GuidanceSettings c;
    c.reference_batch = batch;
    REQUIRE(c.beta == G);
    REQUIRE(c.guidance_form == "reference");
    REQUIRE_FALSE(c.squared_norm);
    SelfGuidance g(c, A, {t});
    CHECK(g.Span(0).first == 0);
    CHECK(g.Span(0).last == H - 3);
    CHECK(g.Scale(0) == Approx(G / (batch * S)));
    Matrix xs = x, eps = eps0;
    StepContext ctx = Context(&xs, &eps, Prediction::kEpsilon, 0.3, 0.95);
    g.OnPrediction(ctx);
    INFO("h=" << h);
    for (int i = 0; i < A * H; ++i) CHECK(eps(i, 0) == Approx(expected[i]).margin(1e-6));
    CHECK(xs == Matrix(x));
  }
}

TEST_CASE("G = 4000 over 101 environments is a per-sample beta of about 19.8 at N = 1", "[samplers]") {
  GuidanceSettings c;  // G 4000, batch 101, decay 0.5
  Eigen::VectorXd w(14);
  for (int j = 0; j < 14; ++j) w[j] = std::pow(0.5, j);
  CHECK(PerSampleScale(c, w) == Approx(4000.0 / (101 * (2.0 - std::pow(0.5, 13)))));
  CHECK(PerSampleScale(c, w) == Approx(19.8).epsilon(0.01));
  c.reference_batch = 404;  // N = 4: four times smaller
  CHECK(PerSampleScale(c, w) == Approx(19.8 / 4).epsilon(0.01));
  c.beta_scale = "per_sample";
  CHECK(PerSampleScale(c, w) == 4000.0);
  CHECK(PerSampleScale(c, Eigen::VectorXd()) == 0.0);
}

TEST_CASE("the aligned overlap compares To-1..H-1-h with the prior shifted by h, the "
          "reference one 0..H-3 with a one-step lead, padded with the last action", "[samplers]") {
  GuidanceTarget t;
  t.active = true;
  t.prior = Eigen::VectorXf(8);
  for (int k = 0; k < 8; ++k) t.prior[k] = static_cast<float>(10 + k);
  t.overlap = ChunkOverlap::Of(8, 2, 3);
  const GuidanceSpan a = MakeGuidanceSpan(t, 1, "aligned");
  CHECK(a.first == 1);
  CHECK(a.last == 4);
  for (int k = 1; k <= 4; ++k) CHECK(a.target[k] == 10 + k + 3);
  const GuidanceSpan r = MakeGuidanceSpan(t, 1, "reference");
  CHECK(r.first == 0);
  CHECK(r.last == 5);
  const float expected[] = {14, 15, 16, 17, 17, 17};  // prior[min(k + 4, 7)]
  for (int k = 0; k <= 5; ++k) CHECK(r.target[k] == expected[k]);
  // h past the aligned overlap: nothing aligned, the reference still guides.
  t.overlap = ChunkOverlap::Of(8, 2, 7);
  CHECK(MakeGuidanceSpan(t, 1, "aligned").empty());
  CHECK(MakeGuidanceSpan(t, 1, "reference").size() == 6);
  CHECK_THROWS_WITH(MakeGuidanceSpan(t, 1, "sideways"), Catch::Contains("guidance_overlap"));
  CHECK_THROWS_WITH(MakeGuidanceSpan(t, 3, "aligned"), Catch::Contains("not a multiple of A=3"));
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


TEST_CASE("the consistency rule moves beta's factor toward its target prior distance",
          "[samplers]") {
  GuidanceSettings fixed = Config(1.0);
  CHECK(NextBetaFactor(fixed, 1.0, 123.0) == 1.0);  // the fixed rule never changes it
  CHECK(NextBetaFactor(fixed, 0.5, 0.0) == 0.5);

  GuidanceSettings c = Config(1.0);
  c.beta_rule = "consistency";
  c.consistency_target = 2.0;
  c.consistency_gain = 0.5;
  CHECK(NextBetaFactor(c, 1.0, 2.0) == 1.0);                        // on target: kept
  CHECK(NextBetaFactor(c, 1.0, 4.0) == Approx(std::exp(0.5)));      // twice the target: up
  CHECK(NextBetaFactor(c, 1.0, 0.0) == Approx(std::exp(-0.5)));     // consistent: down
  CHECK(NextBetaFactor(c, 2.0, 6.0) == Approx(2.0 * std::exp(1.0)));
  // Bounded: a huge distance saturates at beta_factor_max, repeated zeros at the minimum.
  CHECK(NextBetaFactor(c, 1.0, 1e9) == c.beta_factor_max);
  double f = 1.0;
  for (int i = 0; i < 100; ++i) f = NextBetaFactor(c, f, 0.0);
  CHECK(f == c.beta_factor_min);
  CHECK_THROWS_WITH(NextBetaFactor(c, 1.0, std::nan("")),
                    Catch::Contains("prior distance must be finite"));
}

TEST_CASE("the observed motion is the median over dims of the newest observation change",
          "[samplers]") {
  Eigen::MatrixXd obs(5, 2);
  // Changes 0, 0, 1.5, -1.5, 30 (one dim, the agent, moves far): median |change| 1.5.
  obs << 0, 0,  //
      7, 7,     //
      1, 2.5,   //
      4, 2.5,   //
      100, 130;
  CHECK(ObservedMotion(obs) == 1.5);
  // The world stands still, only the agent moves: 0.
  Eigen::MatrixXd still(5, 3);
  still << 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 0, 10, 20;
  CHECK(ObservedMotion(still) == 0.0);
  // Only the two newest steps count; an even count takes the mean of the middle two.
  Eigen::MatrixXd even(4, 3);
  even << 50, 0, 1, 50, 0, 2, 50, 0, 4, 50, 0, 8;
  CHECK(ObservedMotion(even) == Approx(0.5 * (2.0 + 4.0)));
  CHECK(ObservedMotion(Eigen::MatrixXd::Ones(3, 1)) == 0.0);  // a single step: no change yet
  CHECK_THROWS_WITH(ObservedMotion(Eigen::MatrixXd(0, 2)), Catch::Contains("history is empty"));
  Eigen::MatrixXd bad = obs;
  bad(2, 1) = std::nan("");
  CHECK_THROWS_WITH(ObservedMotion(bad), Catch::Contains("not finite"));
}

TEST_CASE("the motion rules turn the observed motion into beta's factor", "[samplers]") {
  // Motion 1.5 per step (as above) and none.
  Eigen::MatrixXd moving(3, 2), still(3, 2);
  moving << 0, 1.5, 0, -1.5, 0, 1.5;
  still << 2, 2, 3, 3, 4, 4;
  GuidanceSettings m = Config(1.0);
  m.beta_rule = "motion";
  m.motion_gain = 2.0;
  m.motion_step = 0.5;
  m.beta_factor_max = 100.0;
  // The running median moves toward the observed motion by at most the step per decision.
  BetaRuleState s;
  s = NextBetaState(m, s, false, 0.0, moving);  // also without a prior (first decision)
  CHECK(s.signal == 0.5);
  CHECK(s.factor == Approx(std::exp(2.0 * 0.5)));
  s = NextBetaState(m, s, true, 123.0, moving);  // the prior distance is not read
  CHECK(s.signal == 1.0);
  s = NextBetaState(m, s, true, 0.0, moving);
  CHECK(s.signal == 1.5);
  s = NextBetaState(m, s, true, 0.0, moving);
  CHECK(s.signal == 1.5);  // at the observed motion: held
  CHECK(s.factor == Approx(std::exp(3.0)));
  // One still step lowers it by one step only (a push against the motion does not reset it).
  s = NextBetaState(m, s, true, 0.0, still);
  CHECK(s.signal == 1.0);
  CHECK(s.factor == Approx(std::exp(2.0)));
  for (int i = 0; i < 5; ++i) s = NextBetaState(m, s, true, 0.0, still);
  CHECK(s.signal == 0.0);
  CHECK(s.factor == 1.0);
  // Between two values it settles at their median: 1.5 twice for each 0, so above 1.
  BetaRuleState q;
  for (int i = 0; i < 30; ++i) {
    q = NextBetaState(m, q, true, 0.0, i % 3 == 2 ? still : moving);
  }
  CHECK(q.signal >= 1.0);
  // Clamped to the factor bounds.
  m.beta_factor_max = 2.0;
  s = NextBetaState(m, BetaRuleState{1.0, 1.5}, true, 0.0, moving);
  CHECK(s.factor == 2.0);

  GuidanceSettings e = Config(1.0);
  e.beta_rule = "motion_mean";
  e.motion_gain = 1.0;
  e.motion_smoothing = 0.25;
  BetaRuleState t = NextBetaState(e, BetaRuleState{}, false, 0.0, moving);
  CHECK(t.signal == Approx(0.25 * 1.5));
  CHECK(t.factor == Approx(std::exp(0.25 * 1.5)));
  t = NextBetaState(e, t, true, 0.0, still);
  CHECK(t.signal == Approx(0.75 * 0.25 * 1.5));

  // The fixed rule leaves the state alone; the consistency rule moves only with a prior.
  const BetaRuleState odd{0.7, 3.0};
  const BetaRuleState fixed = NextBetaState(Config(1.0), odd, true, 50.0, moving);
  CHECK(fixed.factor == 0.7);
  CHECK(fixed.signal == 3.0);
  GuidanceSettings c = Config(1.0);
  c.beta_rule = "consistency";
  c.consistency_target = 2.0;
  CHECK(NextBetaState(c, odd, false, 4.0, moving).factor == 0.7);
  CHECK(NextBetaState(c, odd, true, 4.0, moving).factor == Approx(0.7 * std::exp(0.5)));
  GuidanceSettings bad = Config(1.0);
  bad.beta_rule = "sometimes";
  CHECK_THROWS_WITH(NextBetaState(bad, odd, true, 1.0, moving), Catch::Contains("beta_rule"));
}

TEST_CASE("a target's beta factor multiplies its per-sample scale", "[samplers]") {
  GuidanceTarget doubled = Target();
  doubled.beta_factor = 2.0;
  SelfGuidance g(Config(3.0), 1, {Target(), doubled});
  CHECK(g.Scale(0) == 3.0);
  CHECK(g.Scale(1) == 6.0);
}

}  // namespace sgad
