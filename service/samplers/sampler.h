#pragma once

// Inference-time samplers: the method of the paper (Self-GAD) and every baseline it is
// compared with, behind one interface. A sampler turns observation histories plus each
// client's prior into the chunk to execute; all candidates of all requests of one call
// run as one batched network evaluation per denoising step.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "model/policy.h"
#include "service/samplers/sampler_config.h"

namespace sgad {

/// What a sampler remembers of one client between decisions. Owned by the caller (one
/// per client), so one Sampler serves many clients. Not thread-safe.
struct ClientState {
  bool has_prior = false;  ///< false until the first decision of an episode
  Eigen::MatrixXd prior;   ///< the previously chosen chunk (A x H), unnormalized
  int executed = 0;        ///< actions executed since `prior` was predicted (h)

  /// Forgets the prior, e.g. at episode start.
  void Reset();
  /// Makes `chunk` the prior of the next decision, which comes after `executed_steps`.
  void Accept(const Eigen::MatrixXd& chunk, int executed_steps);
};

/// One decision to make.
struct SamplerRequest {
  Eigen::MatrixXd obs;                 ///< observation history (O x To), oldest first, task units
  const ClientState* state = nullptr;  ///< non-owning view of the client's state; null: no prior
  uint64_t seed = 0;                   ///< seeds all of this decision's noise
};

/// A decision and its diagnostics.
struct SamplerResult {
  Eigen::MatrixXd chunk;                ///< the chunk to execute (A x H), task units
  int num_candidates = 1;               ///< candidates drawn from the strong policy
  int chosen = 0;                       ///< index of the chosen candidate
  std::vector<double> prior_distances;  ///< coherence distance of each candidate to the prior
                                        ///< (task units); empty without a prior
  double time_us = 0.0;                 ///< wall time of the whole batched call, microseconds
};

/// A configured sampler over a strong policy (and a weak one for contrast and bid).
/// Decide is const and thread-safe (policies are only read); the policies must outlive it.
class Sampler {
 public:
  /// Throws std::invalid_argument for settings that cannot work: a weak policy missing for
  /// contrast/bid, mismatched policies, or N > 1 for random, ema and warmstart.
  Sampler(SamplerConfig config, const Policy& strong, const Policy* weak = nullptr);

  /// Decides every request in one batch. Results are in request order. The same
  /// (obs, state, seed) gives the same chunk whether alone or batched with others.
  /// Throws std::invalid_argument on shape mismatches.
  std::vector<SamplerResult> Decide(const std::vector<SamplerRequest>& requests) const;

  /// The settings.
  const SamplerConfig& config() const { return config_; }

 private:
  /// Candidates (unnormalized) of every request from `policy`, N per request, seeded by
  /// stream offset `stream`; guided for selfgad, warm-started for warmstart.
  std::vector<std::vector<Eigen::MatrixXd>> Draw(const Policy& policy,
                                                 const std::vector<SamplerRequest>& requests,
                                                 uint64_t stream, bool guided) const;
  void Validate(const SamplerRequest& r) const;

  SamplerConfig config_;
  const Policy& strong_;  // non-owning
  const Policy* weak_;    // non-owning, may be null
};

/// The seed of candidate `index` of a decision seeded `seed`, for policy stream `stream`.
uint64_t CandidateSeed(uint64_t seed, uint64_t stream, int index);

}  // namespace sgad
