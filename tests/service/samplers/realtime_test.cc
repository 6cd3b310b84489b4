// Delay-aware sampling: RTC's prefix weights and clipped guidance weight for every
// scheduler, the frozen prefix, d = 0, and reactivity, on small untrained policies.

#include "service/samplers/realtime.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "service/samplers/sampler.h"
#include "service/samplers/sampler_settings.h"
#include "tests/support/test_policies.h"

namespace sgad {
namespace {

constexpr int kA = 2, kH = 16, kTo = 2;

Eigen::MatrixXd Prior() {
  Eigen::MatrixXd p(kA, kH);
  for (int k = 0; k < kH; ++k) {
    p(0, k) = 100 + 10 * k;
    p(1, k) = 400 - 5 * k;
  }
  return p;
}

SamplerResult Decide(const Sampler& s, const ClientState* state, uint64_t seed, int delay,
                     double obs = 0.3) {
  return s.Decide({SamplerRequest{testing::SmallObsHistory(obs), state, seed, delay}}).at(0);
}

SamplerConfig DelayAware(bool on, const std::string& name = "selfgad") {
  SamplerConfig c(name, 1);
  c.settings<SelfGadSettings>().delay_aware = on;
  c.settings<SelfGadSettings>().beta = 1000.0;
  return c;
}

double Exp(double w) { return w * std::expm1(w) / (std::exp(1.0) - 1.0); }

}  // namespace

TEST_CASE("RTC's prefix weights: the reference's values at known start, end and total",
          "[samplers][rtc]") {
  // The reference's own example: start 2, end 6, total 10, linear: 1 1 4/5 3/5 2/5 1/5 0 0 0 0.
  const Eigen::VectorXd lin = PrefixWeights(2, 6, 10, "linear");
  const double expected[] = {1, 1, 0.8, 0.6, 0.4, 0.2, 0, 0, 0, 0};
  for (int i = 0; i < 10; ++i) CHECK(lin[i] == Approx(expected[i]).margin(1e-12));
  const Eigen::VectorXd ex = PrefixWeights(2, 6, 10, "exp");
  for (int i = 0; i < 10; ++i) CHECK(ex[i] == Approx(Exp(expected[i])).margin(1e-12));
  CHECK(ex[0] == 1.0);
  CHECK(ex[3] == Approx(0.6 * std::expm1(0.6) / (std::exp(1.0) - 1.0)));
  // start > end is pushed down to end; end = 0 ignores the prefix entirely.
  CHECK(PrefixWeights(8, 4, 6, "linear") == PrefixWeights(4, 4, 6, "linear"));
  CHECK(PrefixWeights(3, 0, 5, "exp").isZero());
  CHECK(PrefixWeights(2, 4, 6, "ones") == Eigen::VectorXd((Eigen::VectorXd(6) << 1, 1, 1, 1, 0, 0).finished()));
  CHECK(PrefixWeights(2, 4, 6, "zeros") == Eigen::VectorXd((Eigen::VectorXd(6) << 1, 1, 0, 0, 0, 0).finished()));
  CHECK_THROWS_WITH(PrefixWeights(1, 2, 3, "cubic"), Catch::Contains("not 'cubic'"));
}

TEST_CASE("RTC's weights over a chunk: 0 before execution, frozen 1s for d, ramp to H-h",
          "[samplers][rtc]") {
  // H = 16, To = 2, h = 4: executed part indices 1..15 (15 of them), overlap 1..11 (11).
  const ChunkOverlap o = ChunkOverlap::Of(kH, kTo, 4);
  REQUIRE(o.size() == 11);
  const Eigen::VectorXd w = RtcWeights(o, kH, 2, "exp");
  CHECK(w[0] == 0.0);                 // never executed
  CHECK(w[1] == 1.0);                 // frozen: d = 2
  CHECK(w[2] == 1.0);
  CHECK(w[3] == Approx(Exp(1.0 - 1.0 / 10.0)));  // j = 2: (2-1-2)/(11-2+1)+1
  CHECK(w[11] == Approx(Exp(1.0 - 9.0 / 10.0)));  // j = 10, the last overlapping index
  for (int k = 12; k < kH; ++k) CHECK(w[k] == 0.0);  // from H - h on: no prior
  CHECK(FrozenCount(o, 2) == 2);
  CHECK(FrozenCount(o, 40) == 11);  // capped at the overlap
  CHECK(FrozenCount(o, 0) == 0);
  // d = 0: no frozen index, the ramp starts at the first executed index.
  const Eigen::VectorXd w0 = RtcWeights(o, kH, 0, "exp");
  CHECK(w0[1] == Approx(Exp(1.0 - 1.0 / 12.0)));
  CHECK(w0[1] < 1.0);
}

TEST_CASE("RTC's clipped guidance weight for every scheduler, at the same signal-to-noise ratio",
          "[samplers][rtc]") {
  const double beta = 5.0;
  // The flow formula min(beta, (1-t)/t * (t^2 + (1-t)^2)/(1-t)^2) at flow time t.
  const auto flow = [&](double t) {
    return std::min(beta, (1 - t) / t * (t * t + (1 - t) * (1 - t)) / ((1 - t) * (1 - t)));
  };
  for (double t : {0.05, 0.2, 0.5, 0.8, 0.95}) CHECK(RtcGuidanceWeight(t, 1 - t, beta) == Approx(flow(t)));
  // DDPM/DDIM: signal sqrt(ab), noise sqrt(1-ab): min(beta, 1/sqrt(ab (1-ab))).
  for (double ab : {0.01, 0.1, 0.5, 0.9, 0.999}) {
    const double s = std::sqrt(ab), n = std::sqrt(1 - ab);
    CHECK(RtcGuidanceWeight(s, n, beta) == Approx(std::min(beta, 1 / std::sqrt(ab * (1 - ab)))));
    CHECK(RtcGuidanceWeight(s, n, beta) == Approx(flow(s / (s + n))));
  }
  // EDM: signal 1, noise sigma: min(beta, (1 + sigma^2)/sigma).
  for (double sigma : {0.002, 0.1, 0.5, 1.0, 3.0, 80.0}) {
    CHECK(RtcGuidanceWeight(1.0, sigma, beta) == Approx(std::min(beta, (1 + sigma * sigma) / sigma)));
    CHECK(RtcGuidanceWeight(1.0, sigma, beta) == Approx(flow(1 / (1 + sigma))));
  }
  // Unclipped in the middle, clipped at both ends; pure noise (t = 0) gives beta.
  CHECK(RtcGuidanceWeight(0.5, 0.5, 10.0) == Approx(2.0));
  CHECK(RtcGuidanceWeight(0.0, 1.0, beta) == beta);
  CHECK(RtcGuidanceWeight(1.0, 0.0, beta) == beta);
}

TEST_CASE("RTC's guidance moves the denoised estimate by (1-t) w W (y - x0) for every prediction",
          "[samplers][rtc]") {
  // One action dimension, H = 4, To = 2, h = 1, d = 1: overlap 1..2, index 1 frozen.
  GuidanceTarget t;
  t.active = true;
  t.overlap = ChunkOverlap::Of(4, 2, 1);
  t.prior = Eigen::VectorXf(4);
  t.prior << 9, 9, 0.5, 0.25;  // new index k is compared with prior index k+1
  t.delay = 1;
  const double beta = 5.0;
  struct Case { Prediction kind; double s, n; };
  for (const Case& cs : {Case{Prediction::kEpsilon, 0.8, 0.6}, Case{Prediction::kSample, 1.0, 0.7},
                         Case{Prediction::kVelocity, 0.3, 0.7}}) {
    RtcGuidance g(beta, "exp", 1, {t});
    const Eigen::VectorXd& w = g.Weights(0);
    REQUIRE(w.size() == 4);
    CHECK(w[0] == 0.0);
    CHECK(w[1] == 1.0);
    CHECK(w[2] == Approx(Exp(0.5)));  // j = 1 of an overlap of 2 from start 1
    CHECK(w[3] == 0.0);
    Matrix x(4, 1), pred(4, 1);
    x << 0.1, -0.2, 0.3, 0.4;
    pred << 0.2, 0.1, -0.1, 0.3;
    StepContext ctx;
    ctx.kind = cs.kind;
    ctx.signal_scale = cs.s;
    ctx.noise_scale = cs.n;
    ctx.sample = &x;
    ctx.prediction = &pred;
    ctx.num_steps = 10;
    Eigen::VectorXf before, after;
    REQUIRE(DenoisedEstimate(ctx, 0, &before));
    g.OnPrediction(ctx);
    REQUIRE(DenoisedEstimate(ctx, 0, &after));
    const double pull = cs.n / (cs.s + cs.n) * RtcGuidanceWeight(cs.s, cs.n, beta);
    const float y[] = {0, 0.5f, 0.25f, 0};
    for (int k = 0; k < 4; ++k) {
      INFO("kind " << static_cast<int>(cs.kind) << " k " << k);
      CHECK(after[k] == Approx(before[k] + pull * w[k] * (y[k] - before[k])).margin(1e-5));
    }
  }
}

TEST_CASE("the frozen prefix equals the prior exactly after sampling, for rtc and delay-aware "
          "selfgad, every scheduler", "[samplers][rtc]") {
  for (const std::string scheduler : {"ddpm", "ddim", "edm", "flow"}) {
    const Policy p = testing::SmallUntrainedPolicy(scheduler, 3);
    for (int h : {1, 4}) {
      ClientState state;
      state.Accept(Prior(), h);
      for (int d : {1, 2, 4}) {
        for (const SamplerConfig& c : {SamplerConfig("rtc", 1), DelayAware(true)}) {
          INFO(scheduler << " " << c.name << " h=" << h << " d=" << d);
          const SamplerResult r = Decide(Sampler(c, p), &state, 11, d);
          for (int k = kTo - 1; k < kTo - 1 + d; ++k) CHECK(r.chunk.col(k) == state.prior.col(k + h));
          // The index after the prefix is the sampler's own, not a copy.
          CHECK(r.chunk.col(kTo - 1 + d) != state.prior.col(kTo - 1 + d + h));
        }
      }
    }
  }
}

TEST_CASE("d = 0 is the non-delayed case: delay-aware selfgad equals selfgad bitwise, rtc freezes "
          "nothing", "[samplers][rtc]") {
  for (const std::string scheduler : {"ddpm", "ddim", "edm", "flow"}) {
    const Policy p = testing::SmallUntrainedPolicy(scheduler, 3);
    ClientState state;
    state.Accept(Prior(), 2);
    INFO(scheduler);
    const SamplerResult plain = Decide(Sampler(DelayAware(false), p), &state, 7, 0);
    CHECK(Decide(Sampler(DelayAware(true), p), &state, 7, 0).chunk == plain.chunk);
    // Without delay awareness the delay changes nothing, bit for bit.
    CHECK(Decide(Sampler(DelayAware(false), p), &state, 7, 3).chunk == plain.chunk);
    SamplerConfig proximal("selfgad_proximal", 1);
    const SamplerResult prox = Decide(Sampler(proximal, p), &state, 7, 3);
    CHECK(prox.chunk == Decide(Sampler(proximal, p), &state, 7, 0).chunk);
    // rtc at d = 0: its first executed action is guided, not copied.
    const SamplerResult rtc0 = Decide(Sampler(SamplerConfig("rtc", 1), p), &state, 7, 0);
    CHECK(rtc0.chunk.col(kTo - 1) != state.prior.col(kTo - 1 + 2));
    // The first decision of an episode has no prior: rtc is random, whatever d.
    ClientState fresh;
    CHECK(Decide(Sampler(SamplerConfig("rtc", 1), p), &fresh, 7, 3).chunk ==
          Decide(Sampler(SamplerConfig("random", 1), p), nullptr, 7, 0).chunk);
  }
}

TEST_CASE("rtc pulls the overlap toward the prior, beta 0 is random", "[samplers][rtc]") {
  const Policy p = testing::SmallUntrainedPolicy("flow", 3);
  ClientState state;
  state.Accept(Prior(), 2);
  SamplerConfig off("rtc", 1);
  off.settings<RtcSettings>().beta = 0.0;
  double free = 0.0, guided = 0.0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const SamplerResult r = Decide(Sampler(SamplerConfig("random", 1), p), &state, seed, 0);
    CHECK(Decide(Sampler(off, p), &state, seed, 0).chunk == r.chunk);
    const SamplerResult g = Decide(Sampler(SamplerConfig("rtc", 1), p), &state, seed, 0);
    for (int k = kTo - 1; k <= 4; ++k) {  // the strongly weighted start of the overlap
      free += (r.chunk.col(k) - state.prior.col(k + 2)).norm();
      guided += (g.chunk.col(k) - state.prior.col(k + 2)).norm();
    }
  }
  INFO("distance to the prior, random " << free << ", rtc " << guided);
  CHECK(guided < 0.5 * free);
}

TEST_CASE("reactivity: a changed observation still changes the part after the frozen prefix",
          "[samplers][rtc]") {
  for (const std::string scheduler : {"ddpm", "flow"}) {
    const Policy p = testing::SmallUntrainedPolicy(scheduler, 3);
    ClientState state;
    state.Accept(Prior(), 1);
    for (const SamplerConfig& c : {SamplerConfig("rtc", 1), DelayAware(true)}) {
      INFO(scheduler << " " << c.name);
      const SamplerResult a = Decide(Sampler(c, p), &state, 5, 2, 0.3);
      const SamplerResult b = Decide(Sampler(c, p), &state, 5, 2, -0.9);
      CHECK(a.chunk.leftCols(kTo - 1 + 2).rightCols(2) == b.chunk.leftCols(kTo - 1 + 2).rightCols(2));
      // Past the overlap (W = 0) the chunk follows the observation (a copier of the prior
      // would not move at all; selfgad starts from the prior, so it moves less than rtc).
      CHECK((a.chunk.col(kH - 1) - b.chunk.col(kH - 1)).norm() > 0.1);
    }
  }
}

TEST_CASE("a negative delay is refused", "[samplers][rtc]") {
  const Policy p = testing::SmallUntrainedPolicy("ddim", 3);
  ClientState state;
  state.Accept(Prior(), 1);
  CHECK_THROWS_WITH(Decide(Sampler(SamplerConfig("rtc", 1), p), &state, 1, -1),
                    Catch::Contains("delay_steps is -1"));
}

}  // namespace sgad
