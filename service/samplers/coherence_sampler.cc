// Coherence sampling: N samples, the one nearest the prior on the overlap is executed.

#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses the candidate nearest the prior (the first without one).
class CoherenceSampler final : public PluginWithSettings<CoherenceSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  int Choose(const Candidates& c) const override {
    return c.has_prior ? ArgMin(*c.prior_distances) : 0;
  }
};

}  // namespace

SamplerInfo CoherenceSamplerInfo() {
  return MakeSamplerInfo<CoherenceSettings, CoherenceSampler>(
      "coherence", "N samples; the nearest to the prior", kNoTraits, {4, 8, 12, 16});
}

}  // namespace sgad
