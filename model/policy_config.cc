#include "model/policy_config.h"

#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "model/unet_denoiser.h"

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
  if (c.relative_actions()) {
    if (c.predict_obs) {
      Fail("policy.action_reference",
           "relative actions need predict_obs: false (a predicted trajectory's observations "
           "have no reference)");
    }
    if (std::find(c.obs_keys.begin(), c.obs_keys.end(), c.action_reference) == c.obs_keys.end()) {
      Fail("policy.action_reference",
           fmt::format("'{}' is not one of policy.obs_keys ({})", c.action_reference,
                       fmt::join(c.obs_keys, ", ")));
    }
    if (c.action_dim > 0 && c.action_reference_dim > c.action_dim) {
      Fail("policy.action_reference_dim",
           fmt::format("{} exceeds action_dim {}", c.action_reference_dim, c.action_dim));
    }
    if (c.obs_dim > 0 && c.action_reference_row >= 0 &&
        c.action_reference_row + c.action_reference_dim > c.obs_dim) {
      Fail("policy.action_reference_row",
           fmt::format("rows {}..{} exceed obs_dim {}", c.action_reference_row,
                       c.action_reference_row + c.action_reference_dim - 1, c.obs_dim));
    }
  } else if (c.action_reference_row != -1) {
    Fail("policy.action_reference_row", "is set but policy.action_reference is empty");
  } else if (c.action_reference_dim != 0) {
    Fail("policy.action_reference_dim", "is set but policy.action_reference is empty");
  }
  if (c.network.time_embed_dim % 2 != 0) {
    Fail("policy.network.time_embed_dim", "must be even");
  }
  if (c.network.type == "unet1d") {
    ValidateUnetConfig(c.network, c.horizon, "policy.network.", "policy.horizon");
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
  CheckFitsInMemory(c, 0, "policy.network");
}

MemoryEstimate EstimateMemory(const PolicyConfig& c, int64_t batch) {
  if (c.network.type == "unet1d") {
    // Exact parameter count; activations: per level, about 14 maps of d_i x L_i per
    // residual block (four per level with the up path and mid) and an im2col copy.
    MemoryEstimate m;
    const int cond = c.obs_as_global_cond ? c.obs_horizon * c.obs_dim : 0;
    m.parameters = static_cast<double>(UnetParameterCount(c.network, c.step_dim(), cond));
    constexpr double kFloat = 4;
    if (batch <= 0) {
      m.bytes = 2 * m.parameters * kFloat;
    } else {
      double per_sample = 0, len = c.horizon;
      for (int d : c.network.down_dims) {
        per_sample += d * len * (4 * 14 + 2.0 * c.network.kernel_size);
        len /= 2;
      }
      m.bytes = 6 * m.parameters * kFloat + static_cast<double>(batch) * per_sample * kFloat;
    }
    return m;
  }
  // The residual MLP: time embedding e -> 4e -> e, input S -> w, blocks of two w x w
  // layers and a FiLM projection of the condition (e + To*O) to 2w, output w -> S.
  const double e = c.network.time_embed_dim, w = c.network.hidden_dim, k = c.network.num_blocks;
  const double sample = static_cast<double>(c.horizon) * c.action_dim;
  const double cond = e + static_cast<double>(c.obs_horizon) * c.obs_dim;
  MemoryEstimate m;
  m.parameters = (e * 4 * e + 4 * e) + (4 * e * e + e) + (sample * w + w) +
                 k * (2 * (w * w + w) + cond * 2 * w + 2 * w) + (w * sample + sample);
  constexpr double kFloat = 4;
  if (batch <= 0) {
    m.bytes = 2 * m.parameters * kFloat;  // weights and their average
  } else {
    // Weights, gradients, two Adam moments, the average, one double accumulation copy;
    // activations kept for backprop: about 8 w-wide rows per block plus input and output.
    const double activations = static_cast<double>(batch) * (8 * w * (k + 1) + 2 * sample + cond);
    m.bytes = 6 * m.parameters * kFloat + 2 * activations * 8;
  }
  return m;
}

void CheckFitsInMemory(const PolicyConfig& c, int64_t batch, const std::string& what, double limit_bytes) {
  if (limit_bytes <= 0) {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    limit_bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0;
    if (limit_bytes <= 0) return;  // unknown: nothing to compare with
  }
  const MemoryEstimate m = EstimateMemory(c, batch);
  if (m.bytes > limit_bytes) {
    Fail(what, fmt::format("would need about {:.1f} GiB ({:.3g} parameters{}), more than the {:.1f} GiB "
                           "available; reduce hidden_dim, num_blocks (unet1d: down_dims), the dims{}",
                           m.bytes / (1 << 30), m.parameters,
                           batch > 0 ? fmt::format(", batch {}", batch) : std::string(),
                           limit_bytes / (1 << 30), batch > 0 ? " or train.batch_size" : ""));
  }
}

}  // namespace sgad
