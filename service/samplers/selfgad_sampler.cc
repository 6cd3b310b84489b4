// Self-GAD: N samples guided toward the prior at every denoising step; with N > 1 the
// one nearest the prior is executed. With delay_aware, the first d executed actions are
// frozen to the prior (service/samplers/realtime.h). Two registered names share the plug-in and the
// settings type: `selfgad` (the reference code's operator by default) and
// `selfgad_proximal` (this project's own, SelfGadProximalDefaults).

#include "common/check/check.h"
#include "service/samplers/realtime.h"
#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Guides every candidate toward the prior; chooses the nearest of N > 1.
class SelfGadSampler final : public PluginWithSettings<SelfGadSettings> {
 public:
  explicit SelfGadSampler(const SamplerConfig& config) : PluginWithSettings(config) {
    SGAD_THROW_UNLESS(settings_.guidance_end >= settings_.guidance_start,
                      "guidance_end must be >= guidance_start");
  }
  std::unique_ptr<StepHook> Guidance(int step_dim,
                                     std::vector<GuidanceTarget> targets) const override {
    if (!settings_.delay_aware) {
      return std::make_unique<SelfGuidance>(settings_, step_dim, std::move(targets));
    }
    auto inner = std::make_unique<SelfGuidance>(settings_, step_dim, targets);
    return std::make_unique<FrozenPrefix>(std::move(inner), step_dim, std::move(targets));
  }
  void Adjust(Eigen::MatrixXd& chunk, const Candidates& c) const override {
    if (settings_.delay_aware && c.has_prior) {
      FreezePrefix(chunk, c.state->prior, c.overlap, c.delay_steps);
    }
  }
  bool StartsFromPrior() const override { return settings_.guidance_init == "prior"; }
  int Choose(const Candidates& c) const override {
    return c.num_samples > 1 && c.has_prior ? ArgMin(*c.prior_distances) : 0;
  }
  BetaRuleState NextBetaState(const BetaRuleState& state, bool has_prior, double chosen_distance,
                              const Eigen::MatrixXd& obs) const override {
    return sgad::NextBetaState(settings_, state, has_prior, chosen_distance, obs);
  }
};

}  // namespace

SamplerInfo SelfGadSamplerInfo() {
  return MakeSamplerInfo<SelfGadSettings, SelfGadSampler>(
      "selfgad", "N samples guided toward the prior (the paper's operator, reference defaults)",
      kGuides, {1, 4});
}

SamplerInfo SelfGadProximalSamplerInfo() {
  return MakeSamplerInfo<SelfGadSettings, SelfGadSampler>(
      "selfgad_proximal",
      "N samples guided by a proximal step on the denoised estimate (this project's variant)",
      kGuides, {1}, SelfGadProximalDefaults());
}

}  // namespace sgad
