// The shipped policy configs load strictly, and cross-field checks catch bad values.

#include "model/policy_config.h"

#include <filesystem>

#include <catch2/catch.hpp>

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
}

}  // namespace
}  // namespace sgad
