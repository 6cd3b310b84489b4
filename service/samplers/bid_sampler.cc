#include "service/samplers/bid_sampler.h"

#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses by backward coherence, then forward contrast.
class BidSampler final : public SamplerPlugin {
 public:
  explicit BidSampler(const SamplerConfig& config) : settings_(config.settings<BidSettings>()) {}
  double DistanceDecay() const override { return settings_.coherence_decay; }
  int Choose(const Candidates& c) const override {
    return SelectBid(*c.strong, *c.weak, c.has_prior ? &c.state->prior : nullptr, c.overlap,
                     settings_.coherence_decay, settings_.num_modes)
        .index;
  }

 private:
  BidSettings settings_;
};

}  // namespace

SamplerInfo BidSamplerInfo() {
  SamplerTraits traits;
  traits.needs_weak = true;
  SamplerInfo info = MakeSamplerInfo<BidSettings, BidSampler>(
      "bid", "N strong and N weak samples; backward coherence, forward contrast", traits);
  info.bench_samples = {15};
  return info;
}

}  // namespace sgad
