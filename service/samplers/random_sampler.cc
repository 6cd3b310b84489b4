// The random sampler: one sample per decision, executed as drawn (no coherence).

#include "service/samplers/registry.h"

namespace sgad {
namespace {

/// Executes its single candidate (the default selection).
class RandomSampler final : public PluginWithSettings<RandomSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
};

}  // namespace

SamplerInfo RandomSamplerInfo() {
  return MakeSamplerInfo<RandomSettings, RandomSampler>(
      "random", "one fresh sample per decision", kSingleSample, {1});
}

}  // namespace sgad
