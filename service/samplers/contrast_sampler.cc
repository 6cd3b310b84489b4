// Contrastive selection: N samples of a strong and of a weak policy; the strong sample
// closest to its peers and farthest from the weak ones is executed.

#include <algorithm>

#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses by forward contrast against the weak policy's candidates.
class ContrastSampler final : public PluginWithSettings<ContrastSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  int Choose(const Candidates& c) const override {
    const int k = std::max(1, c.num_samples / settings_.num_modes);
    return ArgMin(ContrastScores(*c.strong, *c.weak, k, k));
  }
};

}  // namespace

SamplerInfo ContrastSamplerInfo() {
  return MakeSamplerInfo<ContrastSettings, ContrastSampler>(
      "contrast", "N strong and N weak samples; forward contrast", kNeedsWeak, {15});
}

}  // namespace sgad
