#include "clients/bench/policy_bench.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <vector>

#include <omp.h>

#include <fmt/format.h>

#include "common/check/check.h"
#include "common/json/json.h"
#include "model/kernels/kernels.h"
#include "training/learner.h"
#include "model/scheduler.h"

namespace sgad {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

std::string SamplingBench::ToJson() const {
  return JsonLine(Json{{"bench", "policy"},
                       {"scheduler", scheduler},
                       {"steps", steps},
                       {"evaluations", evaluations},
                       {"batch", batch},
                       {"median_us", RoundTo(median_us, 1)},
                       {"p99_us", RoundTo(p99_us, 1)},
                       {"gflops", RoundTo(gflops, 3)},
                       {"peak_fraction", RoundTo(peak_fraction, 4)},
                       {"isa", isa},
                       {"threads", threads},
                       {"impl", "sgad"}});
}

std::string PeakBench::ToJson() const {
  return JsonLine(Json{{"bench", "fma_peak"},
                       {"isa", isa},
                       {"accumulators", accumulators},
                       {"lanes", lanes},
                       {"gflops", RoundTo(gflops, 3)}});
}

PeakBench BenchmarkFmaPeak() {
  const kernels::FmaPeak p = kernels::MeasureFmaPeak(0.05, 5);
  PeakBench out;
  out.isa = p.target;
  out.accumulators = p.accumulators;
  out.lanes = p.lanes;
  out.gflops = p.gflops;
  return out;
}

std::string TrainingBench::ToJson() const {
  return JsonLine(Json{{"bench", "policy_train"},
                       {"batch", batch},
                       {"steps_per_s", RoundTo(steps_per_s, 2)},
                       {"train_samples_per_s", RoundTo(train_samples_per_s, 1)},
                       {"gflops", RoundTo(gflops, 3)}});
}

SamplingBench BenchmarkSampling(const Policy& policy, int batch, int repetitions, uint64_t seed,
                                int threads, double peak_gflops) {
  SGAD_THROW_UNLESS(batch >= 1 && repetitions >= 1 && threads >= 1,
                    "BenchmarkSampling: batch, repetitions and threads must be >= 1 (got " +
                        std::to_string(batch) + ", " + std::to_string(repetitions) + ", " +
                        std::to_string(threads) + ")");
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const PolicyConfig& c = policy.config();
  const Eigen::MatrixXd mid = (policy.obs_normalizer().min() + policy.obs_normalizer().max()) / 2;
  const std::vector<Eigen::MatrixXd> obs(static_cast<size_t>(batch), mid.replicate(1, c.obs_horizon));
  std::vector<uint64_t> seeds(static_cast<size_t>(batch));
  std::vector<double> times;
  for (int r = -1; r < repetitions; ++r) {
    for (int b = 0; b < batch; ++b) {
      seeds[static_cast<size_t>(b)] = seed + static_cast<uint64_t>((r + 1) * batch + b);
    }
    const auto start = std::chrono::steady_clock::now();
    policy.Sample(obs, seeds);
    if (r >= 0) times.push_back(Seconds(start) * 1e6);
  }
  omp_set_num_threads(threads_before);
  std::sort(times.begin(), times.end());
  SamplingBench out;
  out.scheduler = policy.scheduler().name();
  out.steps = policy.scheduler().num_steps();
  out.evaluations = policy.scheduler().evaluations();
  out.batch = batch;
  out.median_us = times[times.size() / 2];
  out.p99_us = times[std::min(times.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(times.size())))];
  const double flop = 2.0 * static_cast<double>(policy.network().MultiplyAddsPerSample()) *
                      out.evaluations * batch;
  out.gflops = flop / (out.median_us * 1e-6) / 1e9;
  out.threads = threads;
  out.isa = kernels::TargetName();
  if (peak_gflops > 0) out.peak_fraction = out.gflops / (threads * peak_gflops);
  return out;
}

TrainingBench BenchmarkTraining(const PolicyConfig& policy, const TrainConfig& train, int steps) {
  if (steps < 1) throw std::invalid_argument("BenchmarkTraining: steps >= 1");
  Learner learner(policy, train);
  const DenoiserShape shape = learner.network().shape();
  Rng rng(static_cast<uint64_t>(train.seed));
  std::vector<Rng> columns;
  for (int b = 0; b < train.batch_size; ++b) {
    columns.emplace_back(static_cast<uint64_t>(train.seed), static_cast<uint64_t>(b) + 1);
  }
  const Matrix x0 = NormalDraws(shape.sample_dim(), &columns).cwiseMax(-1.0f).cwiseMin(1.0f);
  const Matrix obs = NormalDraws(shape.cond_dim(), &columns);
  for (int i = 0; i < 2; ++i) learner.Step(x0, obs, train.optimizer.lr, rng);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) learner.Step(x0, obs, train.optimizer.lr, rng);
  const double seconds = Seconds(start);
  TrainingBench out;
  out.batch = train.batch_size;
  out.steps_per_s = steps / seconds;
  out.train_samples_per_s = out.steps_per_s * train.batch_size;
  // Backward costs two forward passes (gradients w.r.t. weights and inputs).
  out.gflops = 2.0 * 3.0 * static_cast<double>(learner.network().MultiplyAddsPerSample()) *
               out.train_samples_per_s / 1e9;
  return out;
}

}  // namespace sgad
