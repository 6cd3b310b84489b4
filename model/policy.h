#pragma once

// The inference API: observation histories in, action chunks out, both in the
// environment's (unnormalized) units. Many requests, and N candidates of each, run as
// one batched network evaluation per denoising step.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/denoiser.h"
#include "model/normalizer.h"
#include "model/policy_config.h"
#include "model/scheduler.h"

namespace sgad {

namespace internal {
struct PolicyThreads;
}  // namespace internal

/// A trained diffusion policy. Sampling is const and thread-safe (the network is only
/// read); construction and SetScheduler are not.
///
/// Threads. A batch is split into contiguous column shards, one per thread of the calling
/// thread's budget: its OpenMP budget (omp_get_max_threads(), i.e. OMP_NUM_THREADS or
/// omp_set_num_threads), at most the pool's size. Without a step hook, a batch of 9 or
/// more columns is split once for the whole sampling run (shards of at least 4 columns:
/// each shard runs the scheduler's whole loop on its own columns, so there is one
/// fork-join per call, not one per denoising step). With a hook, which sees the whole
/// batch at every step, a batch of 16 or more is split at every network evaluation
/// instead. Shard 0 runs on the caller, the others on a pool of worker threads the policy
/// starts at its first split batch (one worker per further core) and keeps; between jobs
/// they spin briefly, then sleep (common/pool/worker_pool.h). Each shard runs with a
/// budget of one thread, so its matrix products never start threads of their own. A
/// caller whose budget is one thread (inside a WorkerPool share, e.g. the service's
/// request shares, or inside an OpenMP region) computes its whole batch itself, and so
/// does a caller that finds the pool busy with another caller's job: no wait, no
/// deadlock, and never more busy threads than the larger budget. Every column's draws
/// come from its own seed and every kernel computes a column as in a batch of one, so
/// the split never changes a bit.
class Policy {
 public:
  /// From its parts; the normalizers must match config.obs_dim / action_dim and the
  /// network ShapeOf(config) (throws std::invalid_argument).
  Policy(const PolicyConfig& config, Normalizer obs_normalizer, Normalizer action_normalizer,
         std::unique_ptr<Denoiser> network);
  /// Loads a checkpoint (see checkpoint.h); `use_ema` picks the EMA weights (the default,
  /// as Diffusion Policy evaluates) or the raw ones. Throws CheckpointError.
  static Policy Load(const std::string& path, bool use_ema = true);
  /// Stops the policy's worker threads; no Sample may be running.
  ~Policy();
  /// Moves the policy (and its worker threads, if started); no Sample may be running.
  Policy(Policy&&) noexcept;
  /// Move assignment; no Sample may be running on either policy.
  Policy& operator=(Policy&&) noexcept;

  /// Replaces the sampling scheduler by one trained the same way ("ddpm" <-> "ddim", or
  /// other settings of the same type); throws std::invalid_argument otherwise.
  void SetScheduler(const SchedulerConfig& config);

  /// Samples one chunk per request. obs[b] is an (O x To) observation history, oldest
  /// first; seeds[b] seeds request b's noise alone, so equal (obs, seed) pairs give
  /// bit-identical chunks in any batch, at any position in it and with any number of
  /// threads (the network's kernels compute each column as in a batch of one, and a
  /// batch is split across threads by columns; see the class comment).
  /// Returns B chunks (A x H). `options.initial` (if any) is normalized (A*H x B), see
  /// NormalizeChunks. Throws std::invalid_argument on bad shapes.
  std::vector<Eigen::MatrixXd> Sample(const std::vector<Eigen::MatrixXd>& obs,
                                      const std::vector<uint64_t>& seeds,
                                      const SampleOptions& options = {},
                                      StepHook* hook = nullptr) const;

  /// Sample() in normalized units: obs (O*To x B) from NormalizeObs; returns the
  /// trajectories (D*H x B), D = config().step_dim(): actions only (D = A), or each step
  /// [action; observation] for a policy that predicts observations.
  Matrix SampleNormalized(const Matrix& obs, const std::vector<uint64_t>& seeds,
                          const SampleOptions& options = {}, StepHook* hook = nullptr) const;

  /// Flattens and normalizes observation histories (O x To each) to (O*To x B).
  Matrix NormalizeObs(const std::vector<Eigen::MatrixXd>& obs) const;
  /// Flattens and normalizes chunks (A x H each, environment units) to (A*H x B), e.g. a
  /// warm-start prior, as the network sees them when conditioned on obs[b] (O x To): for
  /// a policy with relative actions, chunk b is first made relative to obs[b]'s reference.
  /// obs and chunks have the same length. Throws std::invalid_argument on bad shapes.
  Matrix NormalizeChunks(const std::vector<Eigen::MatrixXd>& chunks,
                         const std::vector<Eigen::MatrixXd>& obs) const;
  /// Inverse of NormalizeChunks (obs[b] is the history column b was sampled for); also
  /// takes trajectories (D*H x B) from SampleNormalized and returns their actions. Throws
  /// std::invalid_argument for other row counts or a wrong number of histories.
  std::vector<Eigen::MatrixXd> UnnormalizeChunks(const Matrix& chunks,
                                                 const std::vector<Eigen::MatrixXd>& obs) const;
  /// The normalized action rows (A*H x B) of trajectories (D*H x B); action chunks
  /// (A*H x B) are returned as they are.
  Matrix ActionRows(const Matrix& traj) const;

  /// The policy's configuration (dims resolved).
  const PolicyConfig& config() const { return config_; }
  /// The sampling scheduler.
  const Scheduler& scheduler() const { return *scheduler_; }
  /// The network.
  const Denoiser& network() const { return *network_; }
  /// Observation normalizer (O dims).
  const Normalizer& obs_normalizer() const { return obs_normalizer_; }
  /// Action normalizer (A dims).
  const Normalizer& action_normalizer() const { return action_normalizer_; }
  /// Network evaluations per sample that ran as column shards on several threads since
  /// construction: a split sampling run adds the scheduler's evaluations() (the whole
  /// schedule's count, also for a warm start that skips steps), a split evaluation 1 (for
  /// tests and benchmarks). Thread-safe.
  int64_t parallel_evaluations() const;

 private:
  PolicyConfig config_;
  Normalizer obs_normalizer_, action_normalizer_;
  std::unique_ptr<Denoiser> network_;
  std::unique_ptr<Scheduler> scheduler_;
  std::unique_ptr<internal::PolicyThreads> threads_;  // the column pool, started on demand

  std::vector<Eigen::MatrixXd> UnnormalizeChunkRows(const Matrix& chunks,
                                                    const std::vector<Eigen::MatrixXd>& obs) const;
  /// The action reference of history `obs` (action_reference_dim values; empty for
  /// absolute actions); `b` names it in errors.
  Eigen::VectorXd Reference(const std::vector<Eigen::MatrixXd>& obs, size_t count, size_t b) const;
  /// A hook-free SampleNormalized run as column shards on the pool, each shard's whole
  /// sampling loop on one thread, into *out; false (nothing computed) when the batch is
  /// not split or the pool is busy.
  bool SampleSplit(const Matrix& obs, const std::vector<uint64_t>& seeds,
                   const SampleOptions& options, Matrix* out) const;
};

}  // namespace sgad
