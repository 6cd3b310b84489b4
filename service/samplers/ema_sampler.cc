#include "service/samplers/ema_sampler.h"

namespace sgad {
namespace {

/// Blends its single candidate with the prior on the overlap.
class EmaSampler final : public SamplerPlugin {
 public:
  explicit EmaSampler(const SamplerConfig& config)
      : settings_(config.settings<EmaSettings>()) {}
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

 private:
  EmaSettings settings_;
};

}  // namespace

SamplerInfo EmaSamplerInfo() {
  SamplerTraits traits;
  traits.single_sample = true;
  SamplerInfo info = MakeSamplerInfo<EmaSettings, EmaSampler>(
      "ema", "temporal ensembling with the prior", traits);
  info.bench_samples = {1};
  return info;
}

}  // namespace sgad
