#include "service/samplers/sampler.h"

#include <omp.h>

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

/// A normalized trajectory (D*H) shifted into new-chunk indices like ShiftPrior: step k
/// holds step k+h, and steps past the end repeat the last one.
Eigen::VectorXf ShiftTrajectory(const Eigen::VectorXf& traj, int step_dim, int executed) {
  const Eigen::Index d = step_dim, h = traj.size() / d;
  Eigen::VectorXf out(traj.size());
  for (Eigen::Index k = 0; k < h; ++k) {
    out.segment(k * d, d) = traj.segment(std::min<Eigen::Index>(k + executed, h - 1) * d, d);
  }
  return out;
}

}  // namespace

void ClientState::Reset() {
  has_prior = false;
  prior.resize(0, 0);
  trajectory.resize(0);
  executed = 0;
  beta_factor = 1.0;
  beta_signal = 0.0;
}

void ClientState::Accept(const Eigen::MatrixXd& chunk, int executed_steps,
                         const Eigen::VectorXf& chunk_trajectory) {
  SGAD_THROW_UNLESS(executed_steps >= 0, "ClientState: negative executed steps");
  prior = chunk;
  trajectory = chunk_trajectory;
  executed = executed_steps;
  has_prior = true;
}

uint64_t CandidateSeed(uint64_t seed, uint64_t stream, int index) {
  return Rng::Mix(Rng::Mix(seed, stream), static_cast<uint64_t>(index));
}

BetaRuleState SamplerPlugin::NextBetaState(const BetaRuleState& state, bool, double,
                                           const Eigen::MatrixXd&) const {
  return state;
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
  SGAD_THROW_UNLESS(r.delay_steps >= 0,
                    "delay_steps is " + std::to_string(r.delay_steps) + ", must be >= 0");
  const bool has_prior = r.state && r.state->has_prior;
  SGAD_THROW_UNLESS(!has_prior || (r.state->prior.rows() == c.action_dim &&
                                   r.state->prior.cols() == c.horizon),
                    "prior is " + Shape(r.state->prior) + ", expected " +
                        std::to_string(c.action_dim) + "x" + std::to_string(c.horizon));
  SGAD_THROW_UNLESS(!has_prior || !c.predict_obs ||
                        r.state->trajectory.size() == static_cast<Eigen::Index>(c.step_dim()) * c.horizon,
                    "the policy predicts observations, but the prior's trajectory has " +
                        std::to_string(r.state->trajectory.size()) + " entries, expected " +
                        std::to_string(c.step_dim() * c.horizon) +
                        " (pass SamplerResult::trajectory to ClientState::Accept)");
}

std::vector<std::vector<Eigen::MatrixXd>> Sampler::Draw(
    const Policy& policy, const std::vector<SamplerRequest>& requests, uint64_t stream,
    bool guided, bool warm, std::vector<std::vector<Eigen::VectorXf>>* trajectories) const {
  const PolicyConfig& c = policy.config();
  const int n = config_.num_samples;
  // A policy that predicts observations is guided and warm-started on its whole
  // (normalized) trajectory; the actions alone are the chunks.
  const bool joint = c.predict_obs;
  if (trajectories) trajectories->assign(joint ? requests.size() : 0, {});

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
        target.prior = joint ? r.state->trajectory : policy.NormalizeChunks({r.state->prior}, {r.obs}).col(0);
        target.beta_factor = r.state->beta_factor;
        target.delay = r.delay_steps;
      }
      for (int i = 0; i < n; ++i) {
        obs.push_back(r.obs);
        seeds.push_back(CandidateSeed(r.seed, stream, i));
        if (guided) targets.push_back(target);
        if (from_prior && !joint) initial.push_back(ShiftPrior(r.state->prior, r.state->executed));
      }
    }
    SampleOptions options;
    Matrix initial_normalized;
    if (from_prior) {
      if (joint) {
        initial_normalized.resize(static_cast<Eigen::Index>(c.step_dim()) * c.horizon,
                                  static_cast<Eigen::Index>(group.size()) * n);
        Eigen::Index col = 0;
        for (size_t b : group) {
          const ClientState& s = *requests[b].state;
          const Eigen::VectorXf shifted = ShiftTrajectory(s.trajectory, c.step_dim(), s.executed);
          for (int i = 0; i < n; ++i) initial_normalized.col(col++) = shifted;
        }
      } else {
        initial_normalized = policy.NormalizeChunks(initial, obs);
      }
      options.initial = &initial_normalized;
    }
    if (from_prior && warm) {
      const int steps = policy.scheduler().num_steps();
      options.noise_initial = true;
      options.first_step = std::min(
          steps - 1, static_cast<int>(std::lround((1.0 - plugin_->WarmStartStrength()) * steps)));
    }
    const std::unique_ptr<StepHook> hook =
        guided ? plugin_->Guidance(c.step_dim(), std::move(targets)) : nullptr;
    SGAD_DEMAND(!guided || hook != nullptr);
    const Matrix traj = policy.SampleNormalized(policy.NormalizeObs(obs), seeds, options, hook.get());
    std::vector<Eigen::MatrixXd> chunks = policy.UnnormalizeChunks(traj, obs);
    Eigen::Index col = 0;
    for (size_t b : group) {
      for (int i = 0; i < n; ++i, ++col) {
        out[b].push_back(std::move(chunks[static_cast<size_t>(col)]));
        if (joint && trajectories) (*trajectories)[b].push_back(traj.col(col));
      }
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
  std::vector<std::vector<Eigen::VectorXf>> trajectories;
  std::vector<std::vector<Eigen::MatrixXd>> strong, weak;
  const int budget = omp_in_parallel() ? 1 : omp_get_max_threads();
  // Inside a share of the pool below, each draw gets half of the caller's budget (the
  // strong one the larger half), so both together use what one would have used.
  const int share_budget[2] = {budget - budget / 2, budget / 2};
  bool concurrent = false;
  const auto draw = [&](int which) {
    if (concurrent) omp_set_num_threads(share_budget[which]);  // the pool restores it after
    if (which == 0) {
      strong = Draw(strong_, requests, kStrongStream, traits_.guides, traits_.warm_starts,
                    &trajectories);
    } else {
      weak = Draw(*weak_, requests, kWeakStream, false, traits_.warm_starts, nullptr);
    }
  };
  bool drawn = false;
  if (traits_.needs_weak && budget >= 2) {
    // The two draws are the same size: one thread each on two cores, half the budget each
    // on more.
    WorkerPool* pool = nullptr;
    {
      std::lock_guard<std::mutex> lock(pool_mu_);
      if (!pool_) pool_ = std::make_unique<WorkerPool>(1);
      pool = pool_.get();
    }
    concurrent = true;
    drawn = pool->TryRun(2, draw);
    concurrent = false;
  }
  if (!drawn) {
    draw(0);
    if (traits_.needs_weak) draw(1);
  }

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
    view.delay_steps = requests[b].delay_steps;
    if (view.has_prior) {
      view.overlap = ChunkOverlap::Of(c.horizon, c.obs_horizon, state->executed);
      result.prior_distances =
          PriorDistances(candidates, state->prior, view.overlap, plugin_->DistanceDecay());
    }
    view.prior_distances = &result.prior_distances;
    result.chosen = plugin_->Choose(view);
    SGAD_DEMAND(result.chosen >= 0 && result.chosen < result.num_candidates);
    result.chunk = candidates[static_cast<size_t>(result.chosen)];
    if (!trajectories.empty()) result.trajectory = trajectories[b][static_cast<size_t>(result.chosen)];
    plugin_->Adjust(result.chunk, view);
    result.beta_factor = state ? state->beta_factor : 1.0;
    BetaRuleState rule{result.beta_factor, state ? state->beta_signal : 0.0};
    if (traits_.guides) {
      const double distance =
          view.has_prior ? result.prior_distances[static_cast<size_t>(result.chosen)] : 0.0;
      rule = plugin_->NextBetaState(rule, view.has_prior, distance, requests[b].obs);
    }
    result.next_beta_factor = rule.factor;
    result.next_beta_signal = rule.signal;
  }
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  for (SamplerResult& r : results) r.time_us = us;
  return results;
}

}  // namespace sgad
