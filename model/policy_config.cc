#include "model/policy_config.h"

#include <fmt/format.h>

namespace sgad {
namespace {

[[noreturn]] void Fail(const std::string& key, const std::string& what) {
  throw ConfigError(fmt::format("<config>: key '{}': {}", key, what));
}

}  // namespace

void CheckPolicyConfig(const PolicyConfig& c) {
  ValidateConfig(c);
  if (c.action_horizon > c.horizon - c.obs_horizon + 1) {
    Fail("policy.action_horizon",
         fmt::format("{} exceeds horizon - obs_horizon + 1 = {}", c.action_horizon,
                     c.horizon - c.obs_horizon + 1));
  }
  if (!c.obs_as_global_cond && !c.predict_obs) {
    Fail("policy.obs_as_global_cond",
         "false needs predict_obs: true (the observations are then imposed on the predicted "
         "trajectory)");
  }
  if (!c.obs_as_global_cond && c.scheduler.type == "edm") {
    Fail("policy.obs_as_global_cond",
         "false (inpainting) works with ddpm, ddim and flow, not edm (its network input is "
         "preconditioned)");
  }
  if (c.network.time_embed_dim % 2 != 0) {
    Fail("policy.network.time_embed_dim", "must be even");
  }
  const DiffusionConfig& d = c.scheduler.diffusion;
  if (d.ddim_steps > d.num_train_steps) {
    Fail("policy.scheduler.diffusion.ddim_steps",
         fmt::format("{} exceeds num_train_steps {}", d.ddim_steps, d.num_train_steps));
  }
  if (d.beta_schedule == "linear" && !(d.beta_start < d.beta_end)) {
    Fail("policy.scheduler.diffusion.beta_start", "must be below beta_end");
  }
  if (!(c.scheduler.edm.sigma_min < c.scheduler.edm.sigma_max)) {
    Fail("policy.scheduler.edm.sigma_min", "must be below sigma_max");
  }
}

}  // namespace sgad
