// Warm start: one sample per decision, denoised from the noised, shifted prior.

#include "service/samplers/registry.h"

namespace sgad {
namespace {

/// Executes its single warm-started candidate.
class WarmstartSampler final : public PluginWithSettings<WarmstartSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  double WarmStartStrength() const override { return settings_.warmstart_strength; }
};

}  // namespace

SamplerInfo WarmstartSamplerInfo() {
  return MakeSamplerInfo<WarmstartSettings, WarmstartSampler>(
      "warmstart", "one sample denoised from the noised, shifted prior",
      kSingleSample | kWarmStarts, {1});
}

}  // namespace sgad
