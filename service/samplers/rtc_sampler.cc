// Real-Time Chunking (sampler `rtc`): N samples from noise guided toward the prior with
// RTC's soft prefix weights and clipped guidance weight, the first d executed actions
// frozen to the prior (service/samplers/realtime.h); with N > 1 the one nearest the prior
// is executed.

#include "service/samplers/realtime.h"
#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

/// Guides every candidate in the manner of RTC; freezes the delayed prefix exactly.
class RtcSampler final : public PluginWithSettings<RtcSettings> {
 public:
  explicit RtcSampler(const SamplerConfig& config) : PluginWithSettings(config) {}
  std::unique_ptr<StepHook> Guidance(int step_dim,
                                     std::vector<GuidanceTarget> targets) const override {
    return std::make_unique<RtcGuidance>(settings_.beta, settings_.prefix_schedule, step_dim,
                                         std::move(targets));
  }
  int Choose(const Candidates& c) const override {
    return c.num_samples > 1 && c.has_prior ? ArgMin(*c.prior_distances) : 0;
  }
  void Adjust(Eigen::MatrixXd& chunk, const Candidates& c) const override {
    if (c.has_prior) FreezePrefix(chunk, c.state->prior, c.overlap, c.delay_steps);
  }
};

}  // namespace

SamplerInfo RtcSamplerInfo() {
  return MakeSamplerInfo<RtcSettings, RtcSampler>(
      "rtc", "Real-Time Chunking: soft prefix guidance toward the prior, the delayed prefix frozen",
      kGuides, {1});
}

}  // namespace sgad
