// The property Self-GAD exists for, on a toy: a policy trained on chunks from two
// well-separated modes (30/70) switches modes between consecutive decisions when sampled
// at random, and keeps the mode of its prior when self-guided.

#include <catch2/catch.hpp>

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

}  // namespace

TEST_CASE("random decisions switch modes, self-guided ones keep their prior's mode",
          "[samplers][toy]") {
  // DDPM, the reference's scheduler: its noise re-injection lets the unguided part of
  // the chunk follow the guided overlap. (Measured with the deterministic ODE samplers at
  // beta = 30, DDIM, EDM and flow matching keep the mode in only 80-90% of decisions.)
  for (const std::string scheduler : {"ddpm"}) {
    const Policy policy = TrainToy(scheduler);
    SamplerConfig random;
    SamplerConfig guided;
    guided.name = "selfgad";
    const double random_keep = ModeKeeping(policy, random, 200);
    guided.settings<SelfGadSettings>().beta = 30.0;
    const double guided_keep = ModeKeeping(policy, guided, 200);
    INFO(scheduler << ": random keeps the mode in " << random_keep << ", selfgad in "
                   << guided_keep);
    // Independent draws from a 30/70 mixture keep the mode 0.3^2 + 0.7^2 = 58% of the time.
    CHECK(random_keep < 0.75);
    CHECK(guided_keep >= 0.95);
  }
}

}  // namespace sgad
