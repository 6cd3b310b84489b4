#include "service/samplers/random_sampler.h"

namespace sgad {
namespace {

/// Executes its single candidate.
class RandomSampler final : public SamplerPlugin {
 public:
  explicit RandomSampler(const SamplerConfig&) {}
};

}  // namespace

SamplerInfo RandomSamplerInfo() {
  SamplerTraits traits;
  traits.single_sample = true;
  SamplerInfo info = MakeSamplerInfo<RandomSettings, RandomSampler>(
      "random", "one fresh sample per decision", traits);
  info.bench_samples = {1};
  return info;
}

}  // namespace sgad
