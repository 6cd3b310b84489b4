// The shipped policy configs load strictly, and cross-field checks catch bad values.

#include "model/policy_config.h"

#include <filesystem>

#include <catch2/catch.hpp>

#include "model/denoiser.h"

namespace sgad {
namespace {

TEST_CASE("Every configs/policy file loads and passes the policy checks") {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SGAD_SOURCE_DIR "/configs/policy")) {
    if (entry.path().extension() != ".yaml") continue;
    INFO(entry.path());
    const auto config = LoadConfig<TrainingRunConfig>(entry.path().string());
    CHECK_NOTHROW(CheckPolicyConfig(config.policy));
    CHECK_NOTHROW(ValidateConfig(config.train));
    ++count;
  }
  CHECK(count >= 3);
}

TEST_CASE("Defaults are the reference recipe") {
  const TrainingRunConfig c;
  CHECK(c.policy.horizon == 16);
  CHECK(c.policy.obs_horizon == 2);
  CHECK(c.policy.scheduler.diffusion.num_train_steps == 100);
  CHECK(c.policy.scheduler.diffusion.beta_schedule == "squaredcos_cap_v2");
  CHECK(c.train.batch_size == 256);
  CHECK(c.train.warmup_steps == 500);
  CHECK(c.train.optimizer.lr == 1e-4);
  CHECK(c.train.optimizer.beta1 == 0.95);
  CHECK(c.train.optimizer.beta2 == 0.999);
  CHECK(c.train.optimizer.weight_decay == 1e-6);
  CHECK(c.train.ema.power == 0.75);
  CHECK(c.train.ema.max_decay == 0.9999);
}

TEST_CASE("Cross-field checks name the key") {
  PolicyConfig c;
  c.action_horizon = 16;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("policy.action_horizon"));
  c = PolicyConfig{};
  c.scheduler.diffusion.ddim_steps = 200;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("ddim_steps"));
  c = PolicyConfig{};
  c.network.time_embed_dim = 7;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("time_embed_dim"));
  CHECK_THROWS_AS(ParseConfig<TrainingRunConfig>("policy: {scheduler: {type: ddpx}}"), ConfigError);
  CHECK_THROWS_AS(ParseConfig<TrainingRunConfig>("policy: {scheduler: {edm: {solver: rk4}}}"), ConfigError);
  CHECK(ParseConfig<TrainingRunConfig>("policy: {scheduler: {edm: {solver: euler}}}").policy.scheduler.edm.solver == "euler");
  c = PolicyConfig{};
  c.obs_as_global_cond = false;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("policy.obs_as_global_cond") &&
                                              Catch::Contains("predict_obs"));
  c.predict_obs = true;
  CHECK_NOTHROW(CheckPolicyConfig(c));
  c.scheduler.type = "edm";
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("edm"));
}

TEST_CASE("Relative actions name an observation key of the policy and no trajectory") {
  PolicyConfig c;
  c.obs_keys = {"effector", "block"};
  c.action_reference = "target";
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("policy.action_reference") &&
                                              Catch::Contains("'target' is not one of policy.obs_keys (effector, block)"));
  c.action_reference = "effector";
  CHECK_NOTHROW(CheckPolicyConfig(c));
  CHECK(c.relative_actions());
  c.action_dim = 2;
  c.action_reference_dim = 3;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("action_reference_dim") &&
                                              Catch::Contains("exceeds action_dim 2"));
  c.action_reference_dim = 2;
  c.obs_dim = 4;
  c.action_reference_row = 3;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("rows 3..4 exceed obs_dim 4"));
  c.action_reference_row = 2;
  CHECK_NOTHROW(CheckPolicyConfig(c));
  c.predict_obs = true;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("predict_obs: false"));
  PolicyConfig absolute;
  absolute.action_reference_row = 0;
  CHECK_THROWS_WITH(CheckPolicyConfig(absolute), Catch::Contains("policy.action_reference is empty"));
  CHECK(ParseConfig<TrainingRunConfig>("policy: {obs_keys: [a], action_reference: a}").policy.action_reference == "a");
}

TEST_CASE("A policy that predicts observations has wider steps and may drop its conditioning") {
  PolicyConfig c;
  c.obs_dim = 20;
  c.action_dim = 2;
  CHECK(c.step_dim() == 2);
  CHECK(ShapeOf(c).sample_dim() == 32);
  CHECK(ShapeOf(c).cond_dim() == 40);
  c.predict_obs = true;
  CHECK(c.step_dim() == 22);  // the reference's PushT layout: 2 actions + 20 observations
  CHECK(ShapeOf(c).sample_dim() == 22 * 16);
  CHECK(ShapeOf(c).cond_dim() == 40);
  c.obs_as_global_cond = false;
  CHECK(ShapeOf(c).cond_dim() == 0);
  const auto parsed = ParseConfig<TrainingRunConfig>(
      "policy: {predict_obs: true, obs_as_global_cond: false}");
  CHECK(parsed.policy.predict_obs);
  CHECK(parsed.policy.inpaints_obs());
}

TEST_CASE("Every size key has an upper bound named in the error") {
  const std::pair<const char*, const char*> cases[] = {
      {"policy: {scheduler: {diffusion: {num_train_steps: 2000000000}}}", "num_train_steps"},
      {"policy: {horizon: 1000000000}", "horizon"},
      {"policy: {network: {hidden_dim: 100000}}", "hidden_dim"},
      {"policy: {network: {num_blocks: 100000}}", "num_blocks"},
      {"policy: {obs_dim: 10000000}", "obs_dim"},
      {"policy: {action_dim: 10000000}", "action_dim"},
      {"policy: {obs_horizon: 100000}", "obs_horizon"},
      {"train: {batch_size: 1000000000}", "batch_size"},
      {"policy: {scheduler: {edm: {num_steps: 100000000}}}", "num_steps"},
  };
  for (const auto& [yaml, key] : cases) {
    INFO(yaml);
    CHECK_THROWS_WITH(ParseConfig<TrainingRunConfig>(yaml), Catch::Contains(key));
  }
}

TEST_CASE("A network or batch that would not fit is refused before allocation, with an estimate") {
  PolicyConfig c;
  c.obs_dim = 20;
  c.action_dim = 2;
  // The PushT recipe: about 0.6 M parameters, a few MB; trained with 256 windows.
  const MemoryEstimate serve = EstimateMemory(c);
  CHECK(serve.parameters > 1e5);
  CHECK(serve.parameters < 1e6);
  CHECK(EstimateMemory(c, 256).bytes > serve.bytes);
  CHECK_NOTHROW(CheckFitsInMemory(c, 256, "train.batch_size", 1e9));
  CHECK_THROWS_WITH(CheckFitsInMemory(c, 256, "train.batch_size", 1e6),
                    Catch::Contains("train.batch_size") && Catch::Contains("GiB") &&
                        Catch::Contains("parameters"));
  // Within every bound, but 16384 wide x 256 blocks is ~500 GB of weights.
  c.network.hidden_dim = 16384;
  c.network.num_blocks = 256;
  CHECK_THROWS_WITH(CheckPolicyConfig(c), Catch::Contains("policy.network") && Catch::Contains("GiB"));
}

}  // namespace
}  // namespace sgad
