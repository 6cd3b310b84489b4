#pragma once

// The sampler benchmark of sgad-bench: the in-process cost of one decision of each
// inference-time sampler, measured side by side in one run.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "model/policy.h"

namespace sgad {

/// A policy of PushT's shapes (O=20, A=2, To=2, H=16) with the default network, untrained
/// (the cost of a decision does not depend on the weights), from `seed`.
Policy UntrainedPushTPolicy(uint64_t seed);
/// The policy at `path`, or UntrainedPushTPolicy(seed) if it is empty; sampling with
/// `scheduler` instead of its own if that is not empty. Throws CheckpointError.
Policy BenchPolicy(const std::string& path, uint64_t seed, const std::string& scheduler);
/// The q-quantile (0..1, nearest rank) of `v`; 0 for an empty `v`. Thread-safe.
double Quantile(std::vector<double> v, double q);

/// What to measure.
struct SamplerBenchOptions {
  std::string checkpoint;       ///< strong policy checkpoint; empty: an untrained PushT-sized policy
  std::string weak_checkpoint;  ///< weak policy for bid; empty: another untrained policy
  std::string scheduler;        ///< override the policy's scheduler type; empty: keep it
  int repetitions = 30;         ///< timed decisions per configuration
  int warmup = 3;               ///< untimed decisions per configuration first
  uint64_t seed = 1;            ///< seeds the decisions (and the untrained networks)
  /// Thread budgets (omp_set_num_threads) to measure every configuration at, interleaved;
  /// each must be >= 1.
  std::vector<int> threads = {1};
};

/// One measured configuration.
struct SamplerBenchRow {
  std::string method;   ///< sampler name
  int samples = 1;      ///< candidates per decision
  std::string scheduler;
  int steps = 0;        ///< denoising steps per sample
  int threads = 1;      ///< thread budget of the decision
  double median_us = 0; ///< median wall time of one decision, microseconds
  double p99_us = 0;    ///< 99th percentile, microseconds

  /// One line of JSON: bench, method, samples, scheduler, steps, threads, median_us, p99_us.
  std::string ToJson() const;
};

/// Runs every registered sampler at each of its benchmark sample counts
/// (SamplerInfo::bench_samples), interleaved round by round so machine load affects all
/// alike. Throws
/// std::runtime_error (e.g. CheckpointError) on bad input. Not thread-safe.
std::vector<SamplerBenchRow> RunSamplerBench(const SamplerBenchOptions& options);

/// Prints rows as JSON lines (json) or as a table, then the ratios the targets are
/// stated in, at the first thread budget measured, against the registry's first sampler at
/// one sample: the first guiding sampler at one sample, and each strong-only multi-sample
/// sampler's largest N against N of it; with more than one budget, also every
/// configuration's speed-up (median at the first budget / median at each other).
void PrintSamplerBench(const std::vector<SamplerBenchRow>& rows, bool json, std::ostream& out);

}  // namespace sgad
