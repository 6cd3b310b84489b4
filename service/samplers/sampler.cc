#include "service/samplers/sampler.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "common/check/check.h"
#include "model/rng.h"
#include "service/samplers/registry.h"
#include "service/samplers/selection.h"

namespace sgad {
namespace {

constexpr uint64_t kStrongStream = 0;
constexpr uint64_t kWeakStream = 1;

std::string Shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

}  // namespace

void ClientState::Reset() {
  has_prior = false;
  prior.resize(0, 0);
  executed = 0;
}

void ClientState::Accept(const Eigen::MatrixXd& chunk, int executed_steps) {
  SGAD_THROW_UNLESS(executed_steps >= 0, "ClientState: negative executed steps");
  prior = chunk;
  executed = executed_steps;
  has_prior = true;
}

uint64_t CandidateSeed(uint64_t seed, uint64_t stream, int index) {
  return Rng::Mix(Rng::Mix(seed, stream), static_cast<uint64_t>(index));
}

std::unique_ptr<StepHook> SamplerPlugin::Guidance(int, std::vector<GuidanceTarget>) const {
  return nullptr;
}
double SamplerPlugin::WarmStartStrength() const { return 0.0; }
bool SamplerPlugin::StartsFromPrior() const { return false; }
double SamplerPlugin::DistanceDecay() const { return kDefaultCoherenceDecay; }
int SamplerPlugin::Choose(const Candidates&) const { return 0; }
void SamplerPlugin::Adjust(Eigen::MatrixXd&, const Candidates&) const {}

Sampler::Sampler(SamplerConfig config, const Policy& strong, const Policy* weak)
    : config_(std::move(config)), strong_(strong), weak_(weak) {
  ValidateConfig(config_);
  const SamplerInfo& info = FindSampler(config_.name);
  traits_ = info.traits;
  SGAD_THROW_UNLESS(!traits_.single_sample || config_.num_samples == 1,
                    "sampler '" + config_.name +
                        "' draws one sample per decision; num_samples must be 1, not " +
                        std::to_string(config_.num_samples));
  if (traits_.needs_weak) {
    SGAD_THROW_UNLESS(weak_ != nullptr, "sampler '" + config_.name + "' needs a weak policy");
    const PolicyConfig& s = strong_.config();
    const PolicyConfig& w = weak_->config();
    SGAD_THROW_UNLESS(s.action_dim == w.action_dim && s.horizon == w.horizon &&
                          s.obs_dim == w.obs_dim && s.obs_horizon == w.obs_horizon,
                      "the weak policy's shapes differ from the strong policy's");
  }
  plugin_ = info.make(config_);
  report_ = config_.Report();
}

void Sampler::Validate(const SamplerRequest& r) const {
  const PolicyConfig& c = strong_.config();
  SGAD_THROW_UNLESS(r.obs.rows() == c.obs_dim && r.obs.cols() == c.obs_horizon,
                    "observation history is " + Shape(r.obs) + ", expected " +
                        std::to_string(c.obs_dim) + "x" + std::to_string(c.obs_horizon));
  const bool has_prior = r.state && r.state->has_prior;
  SGAD_THROW_UNLESS(!has_prior || (r.state->prior.rows() == c.action_dim &&
                                   r.state->prior.cols() == c.horizon),
                    "prior is " + Shape(r.state->prior) + ", expected " +
                        std::to_string(c.action_dim) + "x" + std::to_string(c.horizon));
}

std::vector<std::vector<Eigen::MatrixXd>> Sampler::Draw(const Policy& policy,
                                                        const std::vector<SamplerRequest>& requests,
                                                        uint64_t stream, bool guided,
                                                        bool warm) const {
  const PolicyConfig& c = policy.config();
  const int n = config_.num_samples;

  // Columns of the batched call: request-major, candidate-minor. Warm start and a start
  // from the prior run the requests with a prior apart, since they start from their
  // priors, not from noise.
  const bool exact_prior = guided && plugin_->StartsFromPrior();
  std::vector<std::vector<Eigen::MatrixXd>> out(requests.size());
  std::vector<size_t> cold, hot;
  for (size_t b = 0; b < requests.size(); ++b) {
    const ClientState* s = requests[b].state;
    ((warm || exact_prior) && s && s->has_prior ? hot : cold).push_back(b);
  }
  auto run = [&](const std::vector<size_t>& group, bool from_prior) {
    if (group.empty()) return;
    std::vector<Eigen::MatrixXd> obs;
    std::vector<uint64_t> seeds;
    std::vector<GuidanceTarget> targets;
    std::vector<Eigen::MatrixXd> initial;
    for (size_t b : group) {
      const SamplerRequest& r = requests[b];
      const bool has_prior = r.state && r.state->has_prior;
      GuidanceTarget target;
      if (guided && has_prior) {
        target.active = true;
        target.overlap = ChunkOverlap::Of(c.horizon, c.obs_horizon, r.state->executed);
        target.prior = policy.NormalizeChunks({r.state->prior}).col(0);
      }
      for (int i = 0; i < n; ++i) {
        obs.push_back(r.obs);
        seeds.push_back(CandidateSeed(r.seed, stream, i));
        if (guided) targets.push_back(target);
        if (from_prior) initial.push_back(ShiftPrior(r.state->prior, r.state->executed));
      }
    }
    SampleOptions options;
    Matrix initial_normalized;
    if (from_prior && !warm) {
      // The reference's start: the shifted prior is the sample at the first step.
      initial_normalized = policy.NormalizeChunks(initial);
      options.initial = &initial_normalized;
    } else if (from_prior) {
      initial_normalized = policy.NormalizeChunks(initial);
      const int steps = policy.scheduler().num_steps();
      options.initial = &initial_normalized;
      options.noise_initial = true;
      options.first_step = std::min(
          steps - 1, static_cast<int>(std::lround((1.0 - plugin_->WarmStartStrength()) * steps)));
    }
    std::vector<Eigen::MatrixXd> chunks;
    if (guided) {
      const std::unique_ptr<StepHook> hook = plugin_->Guidance(c.action_dim, std::move(targets));
      SGAD_DEMAND(hook != nullptr);
      chunks = policy.Sample(obs, seeds, options, hook.get());
    } else {
      chunks = policy.Sample(obs, seeds, options, nullptr);
    }
    size_t col = 0;
    for (size_t b : group) {
      for (int i = 0; i < n; ++i) out[b].push_back(std::move(chunks[col++]));
    }
  };
  run(cold, false);
  run(hot, true);
  return out;
}

std::vector<SamplerResult> Sampler::Decide(const std::vector<SamplerRequest>& requests) const {
  const auto start = std::chrono::steady_clock::now();
  for (const SamplerRequest& r : requests) Validate(r);
  std::vector<SamplerResult> results(requests.size());
  if (requests.empty()) return results;

  const PolicyConfig& c = strong_.config();
  const std::vector<std::vector<Eigen::MatrixXd>> strong =
      Draw(strong_, requests, kStrongStream, traits_.guides, traits_.warm_starts);
  std::vector<std::vector<Eigen::MatrixXd>> weak;
  if (traits_.needs_weak) weak = Draw(*weak_, requests, kWeakStream, false, traits_.warm_starts);

  for (size_t b = 0; b < requests.size(); ++b) {
    const ClientState* state = requests[b].state;
    const std::vector<Eigen::MatrixXd>& candidates = strong[b];
    SamplerResult& result = results[b];
    result.num_candidates = static_cast<int>(candidates.size());
    Candidates view;
    view.strong = &candidates;
    view.weak = traits_.needs_weak ? &weak[b] : nullptr;
    view.state = state;
    view.has_prior = state && state->has_prior;
    view.num_samples = config_.num_samples;
    if (view.has_prior) {
      view.overlap = ChunkOverlap::Of(c.horizon, c.obs_horizon, state->executed);
      result.prior_distances =
          PriorDistances(candidates, state->prior, view.overlap, plugin_->DistanceDecay());
    }
    view.prior_distances = &result.prior_distances;
    result.chosen = plugin_->Choose(view);
    SGAD_DEMAND(result.chosen >= 0 && result.chosen < result.num_candidates);
    result.chunk = candidates[static_cast<size_t>(result.chosen)];
    plugin_->Adjust(result.chunk, view);
  }
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  for (SamplerResult& r : results) r.time_us = us;
  return results;
}

}  // namespace sgad
