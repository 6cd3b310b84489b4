#pragma once

// Inference-time samplers: the method of the paper (Self-GAD) and every baseline it is
// compared with, behind one interface. A sampler turns observation histories plus each
// client's prior into the chunk to execute; all candidates of all requests of one call
// run as one batched network evaluation per denoising step.

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Core>

#include "common/pool/worker_pool.h"
#include "model/policy.h"
#include "service/samplers/guidance.h"
#include "service/samplers/overlap.h"
#include "service/samplers/sampler_config.h"

namespace sgad {

/// What a sampler remembers of one client between decisions. Owned by the caller (one
/// per client), so one Sampler serves many clients. Not thread-safe.
struct ClientState {
  bool has_prior = false;  ///< false until the first decision of an episode
  Eigen::MatrixXd prior;   ///< the previously chosen chunk (A x H), unnormalized
  int executed = 0;        ///< actions executed since `prior` was predicted (h)
  /// The prior's whole normalized trajectory (D*H) for a policy that predicts
  /// observations with actions (guidance then acts on both); empty otherwise.
  Eigen::VectorXf trajectory;
  /// Multiplier of the guidance scale for the next decision, set by adaptive beta rules
  /// (GuidanceSettings::beta_rule) from the previous decisions; 1 at episode start and
  /// always 1 under the fixed rule.
  double beta_factor = 1.0;
  /// The adaptive beta rule's own statistic (BetaRuleState::signal); 0 at episode start.
  double beta_signal = 0.0;

  /// Forgets the prior (and the beta rule's state), e.g. at episode start.
  void Reset();
  /// Makes `chunk` (and its normalized `trajectory`, if the policy predicts
  /// observations) the prior of the next decision, which comes after `executed_steps`.
  void Accept(const Eigen::MatrixXd& chunk, int executed_steps,
              const Eigen::VectorXf& trajectory = Eigen::VectorXf());
};

/// One decision to make.
struct SamplerRequest {
  Eigen::MatrixXd obs;                 ///< observation history (O x To), oldest first, task units
  const ClientState* state = nullptr;  ///< non-owning view of the client's state; null: no prior
  uint64_t seed = 0;                   ///< seeds all of this decision's noise
  /// d: the client's measured inference delay, control steps (observation_t.delay_steps):
  /// the new chunk's first d executed actions will have run as the prior's by the time it
  /// arrives. Only delay-aware samplers (rtc, selfgad with delay_aware) use it; >= 0.
  int delay_steps = 0;
};

/// A decision and its diagnostics.
struct SamplerResult {
  Eigen::MatrixXd chunk;                ///< the chunk to execute (A x H), task units
  int num_candidates = 1;               ///< N: strong candidates the sampler chose among
  int chosen = 0;                       ///< index of the chosen candidate, in [0, N)
  std::vector<double> prior_distances;  ///< coherence distance of each candidate to the prior
                                        ///< (task units); empty without a prior
  double time_us = 0.0;                 ///< wall time of the whole batched call, microseconds
  double beta_factor = 1.0;             ///< the factor this decision's guidance scale used
  double next_beta_factor = 1.0;        ///< the factor for the client's next decision
  double next_beta_signal = 0.0;        ///< the beta rule's statistic for the next decision
  /// The chosen candidate's normalized trajectory (D*H) when the policy predicts
  /// observations with actions; empty otherwise. Pass it to ClientState::Accept.
  Eigen::VectorXf trajectory;
};

/// Static properties of a sampler, known without constructing it (registry.cc).
struct SamplerTraits {
  bool needs_weak = false;     ///< draws candidates of a weak policy too (contrast, BID)
  bool single_sample = false;  ///< draws exactly one candidate (num_samples must be 1)
  bool guides = false;         ///< guides denoising toward the prior (Self-GAD)
  bool warm_starts = false;    ///< starts denoising from the noised, shifted prior
};

/// What a sampler's selection sees of one decision. Views; valid during Choose/Adjust only.
struct Candidates {
  const std::vector<Eigen::MatrixXd>* strong = nullptr;  ///< N strong candidates (A x H)
  const std::vector<Eigen::MatrixXd>* weak = nullptr;    ///< N weak ones, or null
  const ClientState* state = nullptr;                    ///< the client's state, or null
  bool has_prior = false;                                ///< state holds a prior
  ChunkOverlap overlap;                                  ///< alignment with the prior
  const std::vector<double>* prior_distances = nullptr;  ///< per candidate; empty without prior
  int num_samples = 1;                                   ///< N
  int delay_steps = 0;                                   ///< the request's delay d, steps
};

/// One sampling method: how it draws (guided or warm-started) and how it chooses among
/// its candidates. Implementations live one per file in service/samplers/ and are
/// listed in registry.cc. Const methods are thread-safe.
class SamplerPlugin {
 public:
  virtual ~SamplerPlugin() = default;
  /// The hook guiding one batched denoising run whose columns map to `targets`, over
  /// trajectories of `step_dim` rows per step (the action size, plus the observation
  /// size for a policy that predicts observations); only called when the sampler's
  /// traits say it guides.
  virtual std::unique_ptr<StepHook> Guidance(int step_dim,
                                             std::vector<GuidanceTarget> targets) const;
  /// Fraction of the schedule re-run from the noised prior, in [0, 1]; only called when
  /// the sampler's traits say it warm-starts.
  virtual double WarmStartStrength() const;
  /// True: requests with a prior start denoising from the shifted prior itself, unnoised,
  /// as the fully noisy sample (Self-GAD's guidance_init "prior"). Default false.
  virtual bool StartsFromPrior() const;
  /// The coherence decay of the candidates' prior distances (reported in every chunk;
  /// samplers that select by coherence use their own setting).
  virtual double DistanceDecay() const;
  /// Index of the chosen strong candidate (default: the first).
  virtual int Choose(const Candidates& c) const;
  /// Adjusts the chosen chunk (A x H, task units) in place (default: nothing).
  virtual void Adjust(Eigen::MatrixXd& chunk, const Candidates& c) const;
  /// The client's beta rule state for its next decision, from the state this decision
  /// used, whether it had a prior, the chosen candidate's prior distance (task units; 0
  /// without a prior) and its observation history `obs` (O x To, task units); only called
  /// for samplers that guide. Default: the state unchanged (a fixed beta).
  virtual BetaRuleState NextBetaState(const BetaRuleState& state, bool has_prior,
                                      double chosen_distance, const Eigen::MatrixXd& obs) const;
};

/// The coherence decay of prior distances for samplers without a setting of their own.
constexpr double kDefaultCoherenceDecay = 0.5;

/// A configured sampler over a strong policy (and a weak one for samplers that need it):
/// draws every request's candidates in one batched evaluation per policy and lets the
/// named plug-in choose. With a weak policy and a thread budget (omp_get_max_threads) of
/// two or more, the strong and the weak draws run at once on a worker pool the sampler
/// starts at its first such decision, each with half the budget (one thread each on two
/// cores; each policy splits its own draw over its half); otherwise one after the other,
/// each split by the policy itself. Either way the candidates have the same bits. Decide
/// is const and thread-safe (policies are only read); the policies must outlive it.
class Sampler {
 public:
  /// Throws std::invalid_argument for settings that cannot work: an unknown name (the
  /// message lists the registered ones), a weak policy missing where one is needed,
  /// mismatched policies, or N > 1 for a single-sample sampler.
  Sampler(SamplerConfig config, const Policy& strong, const Policy* weak = nullptr);

  /// Decides every request in one batch. Results are in request order. The same
  /// (obs, state, seed) gives the same chunk whether alone or batched with others.
  /// Throws std::invalid_argument on shape mismatches.
  std::vector<SamplerResult> Decide(const std::vector<SamplerRequest>& requests) const;

  /// The settings.
  const SamplerConfig& config() const { return config_; }
  /// The sampler's static properties.
  const SamplerTraits& traits() const { return traits_; }
  /// What it reports of its settings (beta, ema lambda, decay).
  const SamplerReport& report() const { return report_; }

 private:
  /// Candidates (unnormalized) of every request from `policy`, N per request, seeded by
  /// stream offset `stream`; guided and warm-started as the traits say. For a policy
  /// that predicts observations, `trajectories` (if not null) receives each candidate's
  /// normalized trajectory.
  std::vector<std::vector<Eigen::MatrixXd>> Draw(
      const Policy& policy, const std::vector<SamplerRequest>& requests, uint64_t stream,
      bool guided, bool warm, std::vector<std::vector<Eigen::VectorXf>>* trajectories) const;
  void Validate(const SamplerRequest& r) const;

  SamplerConfig config_;
  SamplerTraits traits_;
  SamplerReport report_;
  std::unique_ptr<SamplerPlugin> plugin_;
  const Policy& strong_;  // non-owning
  const Policy* weak_;    // non-owning, may be null
  // Runs the strong and weak draws at once; started on demand (Decide is const).
  mutable std::mutex pool_mu_;
  mutable std::unique_ptr<WorkerPool> pool_;
};

/// The seed of candidate `index` of a decision seeded `seed`, for policy stream `stream`.
uint64_t CandidateSeed(uint64_t seed, uint64_t stream, int index);

}  // namespace sgad
