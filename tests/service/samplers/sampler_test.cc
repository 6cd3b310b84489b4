#include "service/samplers/sampler.h"

#include <omp.h>

#include <catch2/catch.hpp>

#include "tests/support/test_policies.h"
#include "service/samplers/guidance.h"
#include "service/samplers/sampler_settings.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

constexpr int kA = 2, kH = 16, kTo = 2, kO = 3;

Policy MakePolicy(const std::string& scheduler, uint64_t seed = 3) {
  return testing::SmallUntrainedPolicy(scheduler, seed);
}

Eigen::MatrixXd Obs(double v) { return testing::SmallObsHistory(v); }

/// A smooth prior inside the action range (task units).
Eigen::MatrixXd Prior() {
  Eigen::MatrixXd p(kA, kH);
  for (int k = 0; k < kH; ++k) {
    p(0, k) = 100 + 10 * k;
    p(1, k) = 400 - 5 * k;
  }
  return p;
}

SamplerConfig Config(const std::string& name, int n = 1, double beta = 40.0) {
  SamplerConfig c(name, n);
  if (name.rfind("selfgad", 0) == 0) c.settings<SelfGadSettings>().beta = beta;
  return c;
}

SamplerResult DecideOne(const Sampler& s, const ClientState* state, uint64_t seed, double obs = 0.3) {
  return s.Decide({SamplerRequest{Obs(obs), state, seed}}).at(0);
}

/// selfgad_proximal's loss (squared norm, decay 0.5, aligned overlap) of a chunk against a
/// prior, normalized units.
double NormalizedLoss(const Policy& p, const Eigen::MatrixXd& chunk, const ClientState& state) {
  const std::vector<Eigen::MatrixXd> obs = {Obs(0)};  // absolute actions: any history
  SamplerConfig c = Config("selfgad_proximal");
  GuidanceTarget t;
  t.active = true;
  t.overlap = ChunkOverlap::Of(kH, kTo, state.executed);
  t.prior = p.NormalizeChunks({state.prior}, obs).col(0);
  SelfGuidance g(c.settings<SelfGadSettings>(), kA, {t});
  return g.Loss(p.NormalizeChunks({chunk}, obs).col(0), 0);
}

}  // namespace

TEST_CASE("a very large proximal beta makes the overlap equal the prior shifted by h", "[samplers]") {
  for (const std::string scheduler : {"ddpm", "ddim", "edm", "flow"}) {
    const Policy p = MakePolicy(scheduler);
    for (int h : {1, 8}) {
      ClientState state;
      state.Accept(Prior(), h);
      const Sampler guided(Config("selfgad_proximal", 1, 1e7), p);
      const SamplerResult r = DecideOne(guided, &state, 17);
      INFO(scheduler << " h=" << h);
      for (int k = kTo - 1; k <= kH - 1 - h; ++k) {
        CHECK((r.chunk.col(k) - state.prior.col(k + h)).cwiseAbs().maxCoeff() < 0.5);  // mm
      }
      // Outside the overlap the chunk is the policy's own (not forced to the prior).
      const SamplerResult free = DecideOne(Sampler(Config("random"), p), &state, 17);
      CHECK((free.chunk.col(kTo) - state.prior.col(kTo + h)).norm() > 1.0);
    }
  }
}

TEST_CASE("with beta = 0 and a start from noise, selfgad equals random for the same seed",
          "[samplers]") {
  for (const std::string scheduler : {"ddpm", "ddim", "edm", "flow"}) {
    const Policy p = MakePolicy(scheduler);
    ClientState state;
    state.Accept(Prior(), 4);
    SamplerConfig paper = Config("selfgad", 1, 0.0);
    paper.settings<SelfGadSettings>().guidance_init = "noise";
    const SamplerResult g = DecideOne(Sampler(paper, p), &state, 5);
    const SamplerResult q = DecideOne(Sampler(Config("selfgad_proximal", 1, 0.0), p), &state, 5);
    const SamplerResult r = DecideOne(Sampler(Config("random"), p), &state, 5);
    INFO(scheduler);
    CHECK(g.chunk == r.chunk);
    CHECK(q.chunk == r.chunk);
  }
}

TEST_CASE("guidance_init prior starts denoising from the shifted prior itself", "[samplers]") {
  for (const std::string scheduler : {"ddpm", "flow"}) {
    const Policy p = MakePolicy(scheduler);
    ClientState a, b;
    a.Accept(Prior(), 1);
    b.Accept(Prior() * 0.5, 1);
    SamplerConfig from_prior = Config("selfgad", 1, 0.0);  // no guidance: only the start differs
    REQUIRE(from_prior.settings<SelfGadSettings>().guidance_init == "prior");
    SamplerConfig from_noise = from_prior;
    from_noise.settings<SelfGadSettings>().guidance_init = "noise";
    INFO(scheduler);
    // From noise the prior does not matter at beta 0; from the prior it does.
    CHECK(DecideOne(Sampler(from_noise, p), &a, 5).chunk == DecideOne(Sampler(from_noise, p), &b, 5).chunk);
    CHECK(DecideOne(Sampler(from_prior, p), &a, 5).chunk != DecideOne(Sampler(from_prior, p), &b, 5).chunk);
    // The first decision has no prior: it starts from noise like random.
    ClientState fresh;
    CHECK(DecideOne(Sampler(from_prior, p), &fresh, 5).chunk ==
          DecideOne(Sampler(Config("random"), p), nullptr, 5).chunk);
  }
}

TEST_CASE("the paper's operator at its reference scale pulls the overlap toward the prior",
          "[samplers]") {
  const Policy p = MakePolicy("ddpm");
  ClientState state;
  state.Accept(Prior(), 1);
  double unguided = 0.0, guided = 0.0;
  SamplerConfig zero = Config("selfgad", 1, 0.0), paper = Config("selfgad", 1, 4000.0);
  for (uint64_t seed = 0; seed < 8; ++seed) {
    unguided += NormalizedLoss(p, DecideOne(Sampler(zero, p), &state, seed).chunk, state);
    guided += NormalizedLoss(p, DecideOne(Sampler(paper, p), &state, seed).chunk, state);
  }
  INFO("loss at beta 0: " << unguided << ", at G = 4000: " << guided);
  CHECK(guided < 0.5 * unguided);
}

TEST_CASE("when nothing overlaps (h = H-To+1) guidance is a no-op", "[samplers]") {
  for (const std::string scheduler : {"ddpm", "flow"}) {
    const Policy p = MakePolicy(scheduler);
    ClientState state;
    state.Accept(Prior(), kH - kTo + 1);
    const SamplerResult g = DecideOne(Sampler(Config("selfgad_proximal", 1, 1e6), p), &state, 9);
    const SamplerResult r = DecideOne(Sampler(Config("random"), p), &state, 9);
    CHECK(g.chunk == r.chunk);
  }
}

TEST_CASE("no prior means no guidance on the first decision", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  ClientState fresh;
  const SamplerResult g = DecideOne(Sampler(Config("selfgad", 1, 1e6), p), &fresh, 9);
  const SamplerResult r = DecideOne(Sampler(Config("random"), p), nullptr, 9);
  CHECK(g.chunk == r.chunk);
  CHECK(g.prior_distances.empty());
}

TEST_CASE("the overlap loss decreases monotonically as the proximal beta grows", "[samplers]") {
  for (const std::string scheduler : {"ddpm", "ddim", "edm", "flow"}) {
    const Policy p = MakePolicy(scheduler);
    ClientState state;
    state.Accept(Prior(), 4);
    double previous = std::numeric_limits<double>::infinity();
    for (double beta : {0.0, 0.1, 1.0, 10.0, 100.0, 1000.0}) {
      const Sampler s(Config("selfgad_proximal", 1, beta), p);
      double mean = 0;
      for (uint64_t seed = 0; seed < 8; ++seed) {
        mean += NormalizedLoss(p, DecideOne(s, &state, seed).chunk, state) / 8;
      }
      INFO(scheduler << " beta=" << beta << " loss=" << mean);
      CHECK(mean < previous);
      previous = mean;
    }
  }
}

TEST_CASE("the same seeds give bit-identical chunks, single and batched", "[samplers]") {
  const Policy p = MakePolicy("ddpm");
  ClientState a, b;
  a.Accept(Prior(), 2);
  b.Accept(Prior() * 0.5, 6);
  for (const SamplerConfig& config :
       {Config("random"), Config("selfgad"), Config("selfgad", 4), Config("selfgad_proximal"),
        Config("coherence", 4)}) {
    const Sampler s(config, p);
    INFO(config.name << " N=" << config.num_samples);
    CHECK(DecideOne(s, &a, 11).chunk == DecideOne(s, &a, 11).chunk);
    const std::vector<SamplerRequest> batch = {{Obs(0.1), &a, 11}, {Obs(-0.4), &b, 12}, {Obs(0.9), nullptr, 13}};
    const std::vector<SamplerResult> x = s.Decide(batch), y = s.Decide(batch);
    REQUIRE(x.size() == 3);
    for (size_t i = 0; i < 3; ++i) CHECK(x[i].chunk == y[i].chunk);
    // Batched equals alone, up to float rounding of the batched matrix kernels.
    const SamplerResult alone = DecideOne(s, &b, 12, -0.4);
    CHECK((x[1].chunk - alone.chunk).cwiseAbs().maxCoeff() < 1e-2);
    CHECK(x[1].chosen == alone.chosen);
  }
}

TEST_CASE("coherence returns the candidate closest to the prior", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  ClientState state;
  state.Accept(Prior(), 3);
  const Sampler s(Config("coherence", 8), p);
  const SamplerResult r = DecideOne(s, &state, 21);
  REQUIRE(r.prior_distances.size() == 8);
  CHECK(r.num_candidates == 8);
  CHECK(r.chosen == ArgMin(r.prior_distances));
  // Its chunk is the one whose distance was reported.
  CHECK(PriorDistances({r.chunk}, state.prior, ChunkOverlap::Of(kH, kTo, 3), 0.5)[0] ==
        Approx(r.prior_distances[static_cast<size_t>(r.chosen)]));
  // Candidates differ, so the choice matters.
  CHECK(*std::max_element(r.prior_distances.begin(), r.prior_distances.end()) >
        r.prior_distances[static_cast<size_t>(r.chosen)] + 1.0);
}

TEST_CASE("temporal ensembling blends the aligned prior into the overlap", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  ClientState state;
  const int h = 5;
  state.Accept(Prior(), h);
  const SamplerResult raw = DecideOne(Sampler(Config("random"), p), &state, 4);
  SamplerConfig c = Config("ema");
  c.settings<EmaSettings>().ema_lambda = 0.25;
  const SamplerResult e = DecideOne(Sampler(c, p), &state, 4);
  for (int k = 0; k < kH - h; ++k) {
    const Eigen::Vector2d expected = 0.25 * state.prior.col(k + h) + 0.75 * raw.chunk.col(k);
    CHECK((e.chunk.col(k) - expected).norm() < 1e-9);
  }
  for (int k = kH - h; k < kH; ++k) CHECK(e.chunk.col(k) == raw.chunk.col(k));
}

TEST_CASE("a policy with relative actions is guided and warm-started in world units", "[samplers]") {
  // The same network and normalizers with absolute actions and with actions relative to
  // observation rows 0..1: the relative policy's chunk minus the reference is the absolute
  // policy's chunk when its prior is the relative one's minus the reference.
  testing::SmallPolicySpec spec;
  spec.obs_keys = {"effector", "phase"};
  const PolicyConfig c = testing::SmallPolicyConfig(spec);
  PolicyConfig rc = c;
  rc.action_reference = "effector";
  rc.action_reference_row = 0;
  rc.action_reference_dim = 2;
  const Normalizer obs(Eigen::VectorXd::Constant(kO, -1), Eigen::VectorXd::Constant(kO, 1));
  const Normalizer act(Eigen::VectorXd::Constant(kA, -300), Eigen::VectorXd::Constant(kA, 300));
  const Policy absolute(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), 3));
  const Policy relative(rc, obs, act, MakeDenoiser<float>(rc.network, ShapeOf(rc), 3));
  const Eigen::MatrixXd hist = Obs(0.6);
  const Eigen::Vector2d ref = hist.col(kTo - 1).head<2>();
  for (const std::string& name : {"selfgad", "warmstart", "random"}) {
    INFO(name);
    const SamplerConfig config = Config(name, 1, 40.0);
    ClientState world, shifted;
    world.Accept(Prior(), 4);
    Eigen::MatrixXd moved = Prior();
    moved.colwise() -= ref;
    shifted.Accept(moved, 4);
    const SamplerResult r = Sampler(config, relative).Decide({SamplerRequest{hist, &world, 21}}).at(0);
    const SamplerResult a = Sampler(config, absolute).Decide({SamplerRequest{hist, &shifted, 21}}).at(0);
    CHECK(((r.chunk.colwise() - ref) - a.chunk).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("warm start begins from the shifted prior", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  ClientState state;
  state.Accept(Prior(), 4);
  SamplerConfig c = Config("warmstart");
  c.settings<WarmstartSettings>().warmstart_strength = 0.1;
  double warm = 0, cold = 0;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    warm += NormalizedLoss(p, DecideOne(Sampler(c, p), &state, seed).chunk, state);
    cold += NormalizedLoss(p, DecideOne(Sampler(Config("random"), p), &state, seed).chunk, state);
  }
  CHECK(warm < 0.5 * cold);
  // Without a prior it is a plain sample.
  CHECK(DecideOne(Sampler(c, p), nullptr, 2).chunk == DecideOne(Sampler(Config("random"), p), nullptr, 2).chunk);
}

TEST_CASE("contrast and bid need a weak policy and choose among strong candidates", "[samplers]") {
  const Policy strong = MakePolicy("ddim", 3);
  const Policy weak = MakePolicy("ddim", 4);
  CHECK_THROWS_WITH(Sampler(Config("bid", 15), strong), Catch::Contains("weak policy"));
  CHECK_THROWS_WITH(Sampler(Config("random", 4), strong), Catch::Contains("num_samples must be 1"));
  ClientState state;
  state.Accept(Prior(), 2);
  const SamplerResult bid = DecideOne(Sampler(Config("bid", 15), strong, &weak), &state, 8);
  CHECK(bid.num_candidates == 15);
  CHECK(bid.chosen >= 0);
  CHECK(bid.chosen < 15);
  // BID only picks among the backward-kept (most coherent) third of the candidates.
  std::vector<double> sorted = bid.prior_distances;
  std::sort(sorted.begin(), sorted.end());
  CHECK(bid.prior_distances[static_cast<size_t>(bid.chosen)] <= sorted[4]);
  const SamplerResult contrast = DecideOne(Sampler(Config("contrast", 6), strong, &weak), nullptr, 8);
  CHECK(contrast.num_candidates == 6);
}

TEST_CASE("strong and weak draws on two threads give the bits of one thread", "[samplers]") {
  // With a budget of two the sampler draws the strong and the weak candidates at once;
  // every candidate, distance and choice must equal the one-thread decision.
  const Policy strong = MakePolicy("ddpm", 3);
  const Policy weak = MakePolicy("ddpm", 4);
  ClientState state;
  state.Accept(Prior(), 2);
  const int before = omp_get_max_threads();
  for (const std::string name : {"bid", "contrast"}) {
    CAPTURE(name);
    const Sampler sampler(Config(name, 15), strong, &weak);
    std::vector<SamplerRequest> requests{{Obs(0.3), &state, 8}, {Obs(-0.2), nullptr, 9}};
    omp_set_num_threads(1);
    const std::vector<SamplerResult> one = sampler.Decide(requests);
    omp_set_num_threads(2);
    const std::vector<SamplerResult> two = sampler.Decide(requests);
    omp_set_num_threads(before);
    REQUIRE(one.size() == two.size());
    for (size_t b = 0; b < one.size(); ++b) {
      CHECK(one[b].chosen == two[b].chosen);
      CHECK(one[b].chunk == two[b].chunk);  // bitwise
      CHECK(one[b].prior_distances == two[b].prior_distances);
    }
  }
}

TEST_CASE("bad requests are rejected with the shapes", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  const Sampler s(Config("random"), p);
  CHECK_THROWS_WITH(s.Decide({SamplerRequest{Eigen::MatrixXd::Zero(2, 2), nullptr, 0}}),
                    Catch::Contains("2x2") && Catch::Contains("3x2"));
  ClientState bad;
  bad.Accept(Eigen::MatrixXd::Zero(2, 3), 1);
  CHECK_THROWS_WITH(s.Decide({SamplerRequest{Obs(0), &bad, 0}}), Catch::Contains("prior"));
}

}  // namespace sgad

namespace sgad {

TEST_CASE("a policy that predicts observations is guided on its whole trajectory", "[samplers]") {
  for (const std::string scheduler : {"ddpm", "flow"}) {
    CAPTURE(scheduler);
    testing::SmallPolicySpec spec;
    spec.scheduler = scheduler;
    PolicyConfig c = testing::SmallPolicyConfig(spec);
    c.predict_obs = true;
    c.obs_as_global_cond = false;
    const Normalizer obs_norm(Eigen::VectorXd::Constant(kO, -1), Eigen::VectorXd::Constant(kO, 1));
    const Normalizer act_norm(Eigen::VectorXd::Zero(kA), Eigen::VectorXd::Constant(kA, 512));
    const Policy p(c, obs_norm, act_norm, MakeDenoiser<float>(c.network, ShapeOf(c), 3));
    const int d = kA + kO;

    const Sampler first(Config("random"), p);
    const SamplerResult r0 = DecideOne(first, nullptr, 11);
    REQUIRE(r0.trajectory.size() == d * kH);
    REQUIRE(r0.chunk.rows() == kA);

    // Without the trajectory, a prior cannot guide a joint policy: a clear refusal.
    ClientState bare;
    bare.Accept(r0.chunk, 4);
    // The aligned overlap (new index k against prior index k+h), so the pull is easy to
    // check; the reference's overlap and start differ only in which indices are compared.
    SamplerConfig aligned = Config("selfgad", 1, 1e7);
    SelfGadSettings& g = aligned.settings<SelfGadSettings>();
    g.beta_scale = "per_sample";
    g.guidance_overlap = "aligned";
    g.guidance_init = "noise";
    g.guidance_form = "proximal";
    const Sampler guided(aligned, p);
    CHECK_THROWS_WITH(DecideOne(guided, &bare, 12), Catch::Contains("trajectory"));

    // With it, a very large beta pulls actions and predicted observations alike onto the
    // prior shifted by h over the overlap.
    const int h = 4;
    ClientState state;
    state.Accept(r0.chunk, h, r0.trajectory);
    const SamplerResult r1 = DecideOne(guided, &state, 12);
    REQUIRE(r1.trajectory.size() == d * kH);
    const ChunkOverlap ov = ChunkOverlap::Of(kH, kTo, h);
    double worst = 0;
    for (int k = ov.first; k <= ov.last; ++k) {
      // Observed rows of steps < To are inpainted, not guided.
      const int rows = k < kTo ? kA : d;
      for (int r = 0; r < rows; ++r) {
        worst = std::max(worst, static_cast<double>(std::abs(r1.trajectory(k * d + r) -
                                                             r0.trajectory((k + h) * d + r))));
      }
    }
    CHECK(worst < 0.05);
    const SamplerResult unguided = DecideOne(first, &state, 12);
    double moved = 0;
    for (int r = kA; r < d; ++r) {
      moved = std::max(moved, static_cast<double>(std::abs(unguided.trajectory(ov.last * d + r) -
                                                           r0.trajectory((ov.last + h) * d + r))));
    }
    CHECK(moved > 0.05);  // the pull is guidance's doing, not a property of the network
  }
}


TEST_CASE("the consistency rule carries a beta factor from decision to decision, the fixed "
          "rule keeps it at exactly 1", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  // A base scale at which this untrained network's guidance is still stable at the
  // factor's cap (16x): at 1000, 16x overshoots and lands farther from the prior.
  SamplerConfig fixed = Config("selfgad", 1, 50.0);
  SamplerConfig adaptive = fixed;
  SelfGadSettings& a = adaptive.settings<SelfGadSettings>();
  a.beta_rule = "consistency";
  a.consistency_target = 1e-6;  // far below any real distance: the factor must rise
  const Sampler s_fixed(fixed, p), s_adaptive(adaptive, p);
  ClientState sf, sa;
  sf.Accept(Prior(), 1);
  sa.Accept(Prior(), 1);
  const SamplerResult rf = DecideOne(s_fixed, &sf, 5);
  const SamplerResult ra = DecideOne(s_adaptive, &sa, 5);
  CHECK(rf.beta_factor == 1.0);
  CHECK(rf.next_beta_factor == 1.0);
  CHECK(ra.beta_factor == 1.0);  // the first guided decision uses the initial factor
  REQUIRE(ra.prior_distances.size() == 1);
  CHECK(ra.prior_distances[0] > 0.0);
  CHECK(ra.next_beta_factor > 1.0);
  CHECK(ra.chunk.isApprox(rf.chunk, 0.0));  // same factor, same chunk
  // The next decision runs with the raised factor: a stronger pull toward the prior.
  sa.beta_factor = ra.next_beta_factor;
  const SamplerResult ra2 = DecideOne(s_adaptive, &sa, 6);
  const SamplerResult rf2 = DecideOne(s_fixed, &sf, 6);
  CHECK(ra2.beta_factor == ra.next_beta_factor);
  CHECK(ra2.prior_distances[0] < rf2.prior_distances[0]);
  // An episode start forgets the factor.
  sa.Reset();
  CHECK(sa.beta_factor == 1.0);
}

TEST_CASE("the motion rule carries its running median from decision to decision and forgets it at an "
          "episode start, under the fixed rule nothing changes", "[samplers]") {
  const Policy p = MakePolicy("ddim");
  SamplerConfig fixed = Config("selfgad", 1, 1000.0);
  SamplerConfig adaptive = fixed;
  SelfGadSettings& a = adaptive.settings<SelfGadSettings>();
  a.beta_rule = "motion";
  a.motion_gain = 1.0;
  a.motion_step = 0.5;
  const Sampler s_fixed(fixed, p), s_adaptive(adaptive, p);
  // Every observation dim moved by 2 between the two steps of the history.
  Eigen::MatrixXd obs = Obs(0.3);
  obs.col(1) = obs.col(0).array() + 2.0;
  ClientState sf, sa;
  sf.Accept(Prior(), 1);
  sa.Accept(Prior(), 1);
  const SamplerResult rf = s_fixed.Decide({SamplerRequest{obs, &sf, 5}}).at(0);
  const SamplerResult ra = s_adaptive.Decide({SamplerRequest{obs, &sa, 5}}).at(0);
  CHECK(rf.next_beta_factor == 1.0);  // the fixed rule: exactly 1, no statistic
  CHECK(rf.next_beta_signal == 0.0);
  CHECK(ra.beta_factor == 1.0);
  CHECK(ra.chunk.isApprox(rf.chunk, 0.0));  // same factor: the same chunk, bit for bit
  CHECK(ra.next_beta_signal == 0.5);        // the running median rose by one step
  CHECK(ra.next_beta_factor == Approx(std::exp(0.5)));
  sa.beta_factor = ra.next_beta_factor;
  sa.beta_signal = ra.next_beta_signal;
  const SamplerResult ra2 = s_adaptive.Decide({SamplerRequest{obs, &sa, 6}}).at(0);
  const SamplerResult rf2 = s_fixed.Decide({SamplerRequest{obs, &sf, 6}}).at(0);
  CHECK(ra2.beta_factor == Approx(std::exp(0.5)));
  CHECK(ra2.next_beta_signal == 1.0);
  CHECK(ra2.prior_distances[0] < rf2.prior_distances[0]);  // the raised factor pulls harder
  // A first decision (no prior) still updates the estimate; an episode start forgets it.
  ClientState fresh;
  const SamplerResult first = s_adaptive.Decide({SamplerRequest{obs, &fresh, 7}}).at(0);
  CHECK(first.next_beta_signal == 0.5);
  sa.Reset();
  CHECK(sa.beta_factor == 1.0);
  CHECK(sa.beta_signal == 0.0);
  // A sampler that does not guide never touches the rule state.
  ClientState sr;
  sr.Accept(Prior(), 1);
  sr.beta_signal = 0.25;
  const SamplerResult rr = Sampler(Config("random"), p).Decide({SamplerRequest{obs, &sr, 5}}).at(0);
  CHECK(rr.next_beta_signal == 0.25);
  CHECK(rr.next_beta_factor == 1.0);
}

}  // namespace sgad
