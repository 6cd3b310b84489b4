#pragma once

// Measurements of the policy core for `sgad-bench policy`: sampling latency per chunk
// and training throughput, with the achieved GFLOP/s from the network's multiply-adds.

#include <cstdint>
#include <string>

#include "model/policy.h"
#include "model/policy_config.h"

namespace sgad {

/// Latency of sampling one batch of chunks with the policy's scheduler.
struct SamplingBench {
  std::string scheduler;  ///< scheduler name
  int steps = 0;          ///< denoising steps
  int evaluations = 0;    ///< network evaluations per sample
  int batch = 0;          ///< chunks per call
  double median_us = 0;   ///< median wall time of one call (microseconds)
  double p99_us = 0;      ///< 99th percentile of the same
  double gflops = 0;      ///< 2 * multiply-adds / median time
  double peak_fraction = 0;  ///< gflops / (threads x one core's measured FMA peak); 0 if unknown
  std::string isa;        ///< instruction set the kernels dispatched to
  int threads = 1;        ///< OpenMP threads the sampling could use

  /// One JSON object on one line with fields bench="policy", scheduler, steps,
  /// evaluations, batch, median_us, p99_us, gflops, peak_fraction, isa, threads, and
  /// impl="sgad".
  std::string ToJson() const;
};

/// One core's float32 FMA throughput on the kernels' instruction set (kernels.h).
struct PeakBench {
  std::string isa;       ///< dispatched instruction set
  int accumulators = 0;  ///< independent vector accumulators of the loop
  int64_t lanes = 0;     ///< floats per vector
  double gflops = 0;     ///< measured peak, one core

  /// One JSON object on one line with bench="fma_peak" and the fields above.
  std::string ToJson() const;
};

/// Measures PeakBench (best of a few rounds of at least 50 ms each).
PeakBench BenchmarkFmaPeak();

/// Training throughput of Learner::Step on random data.
struct TrainingBench {
  int batch = 0;                  ///< samples per step
  double steps_per_s = 0;         ///< optimizer steps per second
  double train_samples_per_s = 0; ///< steps_per_s * batch
  double gflops = 0;              ///< 2 * 3 * forward multiply-adds * samples / s

  /// One JSON object on one line with bench="policy_train" and the fields above.
  std::string ToJson() const;
};

/// Times `repetitions` calls of policy.Sample on `batch` copies of a mid-range
/// observation history (after one warm-up call), with up to `threads` OpenMP threads.
/// Seeds derive from `seed`. With peak_gflops > 0 (one core's FMA peak), sets
/// peak_fraction = gflops / (threads * peak_gflops).
SamplingBench BenchmarkSampling(const Policy& policy, int batch, int repetitions, uint64_t seed,
                                int threads = 1, double peak_gflops = 0);

/// Times `steps` training steps (after 2 warm-up steps) of a fresh learner for `policy`
/// (obs_dim and action_dim set) with `train`'s batch size, shards and optimizer.
TrainingBench BenchmarkTraining(const PolicyConfig& policy, const TrainConfig& train, int steps);

}  // namespace sgad
