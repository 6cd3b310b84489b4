#include "service/samplers/contrast_sampler.h"

#include <algorithm>

#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses by forward contrast against the weak policy's candidates.
class ContrastSampler final : public SamplerPlugin {
 public:
  explicit ContrastSampler(const SamplerConfig& config)
      : settings_(config.settings<ContrastSettings>()) {}
  double DistanceDecay() const override { return settings_.coherence_decay; }
  int Choose(const Candidates& c) const override {
    const int k = std::max(1, c.num_samples / settings_.num_modes);
    return ArgMin(ContrastScores(*c.strong, *c.weak, k, k));
  }

 private:
  ContrastSettings settings_;
};

}  // namespace

SamplerInfo ContrastSamplerInfo() {
  SamplerTraits traits;
  traits.needs_weak = true;
  SamplerInfo info = MakeSamplerInfo<ContrastSettings, ContrastSampler>(
      "contrast", "N strong and N weak samples; forward contrast", traits);
  info.bench_samples = {15};
  return info;
}

}  // namespace sgad
