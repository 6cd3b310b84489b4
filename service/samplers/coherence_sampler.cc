#include "service/samplers/coherence_sampler.h"

#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses the candidate nearest the prior (the first without one).
class CoherenceSampler final : public SamplerPlugin {
 public:
  explicit CoherenceSampler(const SamplerConfig& config)
      : settings_(config.settings<CoherenceSettings>()) {}
  double DistanceDecay() const override { return settings_.coherence_decay; }
  int Choose(const Candidates& c) const override {
    return c.has_prior ? ArgMin(*c.prior_distances) : 0;
  }

 private:
  CoherenceSettings settings_;
};

}  // namespace

SamplerInfo CoherenceSamplerInfo() {
  SamplerTraits traits;

  SamplerInfo info = MakeSamplerInfo<CoherenceSettings, CoherenceSampler>(
      "coherence", "N samples; the nearest to the prior", traits);
  info.bench_samples = {4, 8, 12, 16};
  return info;
}

}  // namespace sgad
