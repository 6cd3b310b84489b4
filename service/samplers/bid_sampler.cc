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

/// The reference code's BID: contrast over all candidates, then the nearest `factor` to the
/// prior.
class BidForkSampler final : public PluginWithSettings<BidForkSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  int Choose(const Candidates& c) const override {
    return SelectBidFork(*c.strong, *c.weak, c.has_prior ? &c.state->prior : nullptr, c.overlap,
                         settings_.coherence_decay, settings_.factor)
        .index;
  }
};

}  // namespace

SamplerInfo BidForkSamplerInfo() {
  return MakeSamplerInfo<BidForkSettings, BidForkSampler>(
      "bid_fork",
      "BID as the paper's reference code runs it: contrast over all N strong and N weak, "
      "then the best of the factor nearest the prior",
      kNeedsWeak, {15});
}

SamplerInfo BidSamplerInfo() {
  return MakeSamplerInfo<BidSettings, BidSampler>(
      "bid", "N strong and N weak samples; backward coherence, forward contrast", kNeedsWeak,
      {15});
}

}  // namespace sgad
