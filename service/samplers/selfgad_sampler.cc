#include "service/samplers/selfgad_sampler.h"

#include "common/check/check.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Guides every candidate toward the prior; chooses the nearest of N > 1.
class SelfGadSampler final : public SamplerPlugin {
 public:
  explicit SelfGadSampler(const SamplerConfig& config)
      : settings_(config.settings<SelfGadSettings>()) {
    SGAD_THROW_UNLESS(settings_.guidance_end >= settings_.guidance_start,
                      "guidance_end must be >= guidance_start");
  }
  std::unique_ptr<StepHook> Guidance(int action_dim,
                                     std::vector<GuidanceTarget> targets) const override {
    return std::make_unique<SelfGuidance>(settings_, action_dim, std::move(targets));
  }
  double DistanceDecay() const override { return settings_.coherence_decay; }
  int Choose(const Candidates& c) const override {
    return c.num_samples > 1 && c.has_prior ? ArgMin(*c.prior_distances) : 0;
  }

 private:
  SelfGadSettings settings_;
};

}  // namespace

SamplerInfo SelfGadSamplerInfo() {
  SamplerTraits traits;
  traits.guides = true;
  SamplerInfo info = MakeSamplerInfo<SelfGadSettings, SelfGadSampler>(
      "selfgad", "N samples guided toward the prior (the paper's method)", traits);
  info.bench_samples = {1, 4};
  return info;
}

}  // namespace sgad
