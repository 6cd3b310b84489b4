// Temporal ensembling: one sample per decision, blended with the shifted prior.

#include "service/samplers/registry.h"

namespace sgad {
namespace {

/// Blends its single candidate with the prior on the overlap.
class EmaSampler final : public PluginWithSettings<EmaSettings> {
 public:
  using PluginWithSettings::PluginWithSettings;
  void Adjust(Eigen::MatrixXd& chunk, const Candidates& c) const override {
    if (!c.has_prior) return;
    // pred[0 : H-h] = lambda * prior[h : H] + (1 - lambda) * pred[0 : H-h]
    const ClientState& state = *c.state;
    const int overlap_len = static_cast<int>(chunk.cols()) - state.executed;
    if (overlap_len > 0) {
      const double lam = settings_.ema_lambda;
      chunk.leftCols(overlap_len) = lam * state.prior.middleCols(state.executed, overlap_len) +
                                    (1.0 - lam) * chunk.leftCols(overlap_len);
    }
  }
};

}  // namespace

SamplerInfo EmaSamplerInfo() {
  return MakeSamplerInfo<EmaSettings, EmaSampler>(
      "ema", "temporal ensembling with the prior", kSingleSample, {1});
}

}  // namespace sgad
