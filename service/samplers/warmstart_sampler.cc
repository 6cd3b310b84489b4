#include "service/samplers/warmstart_sampler.h"

namespace sgad {
namespace {

/// Executes its single warm-started candidate.
class WarmstartSampler final : public SamplerPlugin {
 public:
  explicit WarmstartSampler(const SamplerConfig& config)
      : settings_(config.settings<WarmstartSettings>()) {}
  double WarmStartStrength() const override { return settings_.warmstart_strength; }

 private:
  WarmstartSettings settings_;
};

}  // namespace

SamplerInfo WarmstartSamplerInfo() {
  SamplerTraits traits;
  traits.single_sample = true;
  traits.warm_starts = true;
  SamplerInfo info = MakeSamplerInfo<WarmstartSettings, WarmstartSampler>(
      "warmstart", "one sample denoised from the noised, shifted prior", traits);
  info.bench_samples = {1};
  return info;
}

}  // namespace sgad
