// Bidirectional decoding (BID): N samples of a strong and of a weak policy, filtered by
// coherence with the prior (backward), then chosen by contrast (forward).

#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Chooses by backward coherence, then forward contrast.
class BidSampler final : public PluginWithSettings<BidSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  int Choose(const Candidates& c) const override {
    return SelectBid(*c.strong, *c.weak, c.has_prior ? &c.state->prior : nullptr, c.overlap,
                     settings_.coherence_decay, settings_.num_modes)
        .index;
  }
};

}  // namespace

SamplerInfo BidSamplerInfo() {
  return MakeSamplerInfo<BidSettings, BidSampler>(
      "bid", "N strong and N weak samples; backward coherence, forward contrast", kNeedsWeak,
      {15});
}

}  // namespace sgad
