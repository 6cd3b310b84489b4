// The property Self-GAD exists for, on a toy: a policy trained on chunks from two
// well-separated modes (30/70) switches modes between consecutive decisions when sampled
// at random, and keeps the mode of its prior when self-guided. And the property that
// keeps it from being a copy of the prior: when the observation changes, guided chunks
// follow the new observation where they do not overlap the prior.

#include <functional>

#include <catch2/catch.hpp>

#include "model/denoiser.h"
#include "training/learner.h"

#include "service/samplers/sampler.h"
#include "service/samplers/sampler_settings.h"
#include "tests/support/test_policies.h"

namespace sgad {
namespace {

constexpr int kH = 8, kTo = 2, kExecuted = 4;
constexpr float kModeA = -0.5f, kModeB = 0.5f;  // 30% and 70% of the chunks

/// n chunks (1 x H each, flattened), each a slow ramp around one mode, one per column.
Matrix DrawChunks(int n, Rng& rng) {
  Matrix x(kH, n);
  for (int i = 0; i < n; ++i) {
    const float mode = rng.Uniform() < 0.3 ? kModeA : kModeB;
    const float offset = 0.03f * static_cast<float>(rng.Normal());
    for (int k = 0; k < kH; ++k) x(k, i) = mode + offset + 0.01f * static_cast<float>(k);
  }
  return x;
}

Policy TrainToy(const std::string& scheduler) {
  testing::ToyPolicySpec spec;
  spec.scheduler = scheduler;
  spec.horizon = kH;
  spec.obs_horizon = kTo;
  spec.action_horizon = kExecuted;
  spec.hidden_dim = 128;
  spec.num_steps = 3000;
  spec.batch = 128;
  return testing::TrainToyPolicy(spec, DrawChunks);
}

/// Runs `decisions` consecutive decisions of one client; returns the share of decisions
/// whose executed actions stay in the mode of the previous decision.
double ModeKeeping(const Policy& policy, const SamplerConfig& config, int decisions) {
  const Sampler sampler(config, policy);
  ClientState state;
  int kept = 0, previous_mode = 0;
  for (int d = 0; d < decisions; ++d) {
    const SamplerResult r =
        sampler.Decide({SamplerRequest{Eigen::MatrixXd::Zero(1, kTo), &state, 500u + d}}).at(0);
    const double executed = r.chunk.block(0, kTo - 1, 1, kExecuted).mean();
    const int mode = executed > 0 ? 1 : -1;
    if (d > 0 && mode == previous_mode) ++kept;
    previous_mode = mode;
    state.Accept(r.chunk, kExecuted);
  }
  return static_cast<double>(kept) / (decisions - 1);
}

/// A toy that reacts to its observation: the observation (1-D, both history steps) is a
/// target o in {-1, 1}, and every chunk is a slow ramp around 0.5 * o. Trained like
/// TrainToyPolicy, with the observations drawn alongside the chunks.
Policy TrainReactiveToy() {
  PolicyConfig pc;
  pc.horizon = kH;
  pc.obs_horizon = kTo;
  pc.action_horizon = kExecuted;
  pc.obs_dim = 1;
  pc.action_dim = 1;
  pc.network.hidden_dim = 128;
  pc.network.num_blocks = 2;
  pc.network.time_embed_dim = 16;
  pc.scheduler.type = "ddpm";
  TrainConfig tc;
  tc.seed = 1;
  tc.optimizer.lr = 2e-3;
  tc.warmup_steps = 100;
  tc.num_steps = 3000;
  const int batch = 128;
  Learner learner(pc, tc);
  Rng data_rng(2), noise_rng(3);
  Matrix chunks(kH, batch), obs(kTo, batch);
  for (int64_t step = 0; step < tc.num_steps; ++step) {
    for (int i = 0; i < batch; ++i) {
      const float o = data_rng.Uniform() < 0.5 ? -1.0f : 1.0f;
      const float offset = 0.03f * static_cast<float>(data_rng.Normal());
      for (int k = 0; k < kH; ++k) chunks(k, i) = 0.5f * o + offset + 0.01f * static_cast<float>(k);
      obs.col(i).setConstant(o);
    }
    learner.Step(chunks, obs, CosineWarmupLr(tc.optimizer.lr, step, tc.warmup_steps, tc.num_steps),
                 noise_rng);
  }
  auto net = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  net->mutable_params() = learner.ema().values();
  const Normalizer unit(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  return Policy(pc, unit, unit, std::move(net));
}

/// One decision: the chunk (1 x H) for observation history `obs` given the client state.
using Decider = std::function<Eigen::MatrixXd(const Eigen::MatrixXd& obs, const ClientState& state,
                                              uint64_t seed)>;

/// The share of trials in which a client that made three decisions under target +1 then
/// sees target -1 and answers with a chunk whose actions past the overlap with its prior
/// (indices `first_free`..H-1) lie on the new target's side.
double Reactivity(const Decider& decide, int first_free, int trials) {
  int reacted = 0;
  for (int trial = 0; trial < trials; ++trial) {
    ClientState state;
    const uint64_t seed = 9000u + 10u * static_cast<uint64_t>(trial);
    for (int d = 0; d < 3; ++d) {
      state.Accept(decide(Eigen::MatrixXd::Constant(1, kTo, 1.0), state, seed + d), kExecuted);
    }
    const Eigen::MatrixXd after = decide(Eigen::MatrixXd::Constant(1, kTo, -1.0), state, seed + 3);
    const double tail = after.block(0, first_free, 1, kH - first_free).mean();
    if (tail < 0.0) ++reacted;
  }
  return static_cast<double>(reacted) / trials;
}

Decider WithSampler(const Policy& policy, const SamplerConfig& config) {
  auto sampler = std::make_shared<Sampler>(config, policy);
  return [sampler](const Eigen::MatrixXd& obs, const ClientState& state, uint64_t seed) {
    return sampler->Decide({SamplerRequest{obs, &state, seed}}).at(0).chunk;
  };
}

}  // namespace

TEST_CASE("guided chunks follow a changed observation past the overlap where a copy of the "
          "prior does not", "[samplers][toy]") {
  const Policy policy = TrainReactiveToy();
  // Past the aligned overlap (To-1 .. H-1-h) nothing ties the chunk to its prior.
  const int first_free = kH - kExecuted;
  const int trials = 20;

  // A sampler that copies the prior (shifted by h, padded with its last action) keeps the
  // old target everywhere: it must fail this test.
  const Decider copying = [&policy](const Eigen::MatrixXd& obs, const ClientState& state, uint64_t seed) {
    if (!state.has_prior) {
      return Sampler(SamplerConfig("random"), policy).Decide({SamplerRequest{obs, &state, seed}}).at(0).chunk;
    }
    return Eigen::MatrixXd(ShiftPrior(state.prior, state.executed));
  };
  const double copy_share = Reactivity(copying, first_free, trials);
  INFO("the copying sampler reacts in " << copy_share);
  CHECK(copy_share < 0.9);  // fails the criterion below
  CHECK(copy_share == 0.0);

  const double random_share = Reactivity(WithSampler(policy, SamplerConfig("random")), first_free, trials);
  INFO("random reacts in " << random_share);
  CHECK(random_share >= 0.9);

  SamplerConfig paper("selfgad");  // the reference's operator with its defaults
  paper.settings<SelfGadSettings>().guidance_overlap = "aligned";
  const double paper_share = Reactivity(WithSampler(policy, paper), first_free, trials);
  SamplerConfig proximal("selfgad_proximal");
  proximal.settings<SelfGadSettings>().beta = 30.0;  // the mode-keeping test's beta
  const double proximal_share = Reactivity(WithSampler(policy, proximal), first_free, trials);
  // With its own overlap the paper's operator compares indices 0..H-3: only H-2 and H-1
  // are free. At the G tuned on dynamic PushT (1000, the main job's) it reacts; at the
  // reference's G = 4000 (19.7 per sample here) it pulls the whole chunk onto the prior
  // and fails exactly like the copying sampler (measured: 0 of 20 trials; 2 of 20 when
  // started from noise): on this toy the scale, not the overlap or the start, decides.
  SamplerConfig tuned("selfgad");
  tuned.settings<SelfGadSettings>().beta = 1000.0;
  const double reference_share = Reactivity(WithSampler(policy, tuned), kH - 2, trials);
  const double g4000_share = Reactivity(WithSampler(policy, SamplerConfig("selfgad")), kH - 2, trials);
  INFO("selfgad (aligned overlap) reacts in " << paper_share << ", selfgad G 1000 (its defaults "
       "otherwise) in " << reference_share << ", selfgad G 4000 in " << g4000_share
       << ", selfgad_proximal beta 30 in " << proximal_share);
  CHECK(paper_share >= 0.9);
  CHECK(reference_share >= 0.9);
  CHECK(proximal_share >= 0.9);
  CHECK(g4000_share < 0.9);
  CHECK(Reactivity(copying, kH - 2, trials) < 0.9);  // fails this one too
}

TEST_CASE("random decisions switch modes, self-guided ones keep their prior's mode",
          "[samplers][toy]") {
  // DDPM, the reference's scheduler: its noise re-injection lets the unguided part of
  // the chunk follow the guided overlap. (Measured with the deterministic ODE samplers at
  // beta = 30, DDIM, EDM and flow matching keep the mode in only 80-90% of decisions.)
  for (const std::string scheduler : {"ddpm"}) {
    const Policy policy = TrainToy(scheduler);
    SamplerConfig random;
    SamplerConfig guided;
    guided.name = "selfgad_proximal";
    const double random_keep = ModeKeeping(policy, random, 200);
    guided.settings<SelfGadSettings>().beta = 30.0;
    const double guided_keep = ModeKeeping(policy, guided, 200);
    INFO(scheduler << ": random keeps the mode in " << random_keep << ", selfgad_proximal in "
                   << guided_keep);
    // Independent draws from a 30/70 mixture keep the mode 0.3^2 + 0.7^2 = 58% of the time.
    CHECK(random_keep < 0.75);
    CHECK(guided_keep >= 0.95);
  }
}

}  // namespace sgad
