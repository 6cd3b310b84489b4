#include "model/policy.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>

#include "common/pool/worker_pool.h"
#include "model/checkpoint.h"
#include "model/inpainting.h"

namespace sgad {
namespace {

/// Stacks (rows x cols) matrices as flattened columns after normalizing their rows.
Matrix FlattenNormalized(const std::vector<Eigen::MatrixXd>& items, const Normalizer& norm,
                         int cols, const char* what) {
  Matrix out(static_cast<Eigen::Index>(norm.dim()) * cols, static_cast<Eigen::Index>(items.size()));
  for (size_t b = 0; b < items.size(); ++b) {
    const Eigen::MatrixXd& m = items[b];
    if (m.rows() != norm.dim() || m.cols() != cols) {
      throw std::invalid_argument(std::string("Policy: ") + what + " " + std::to_string(b) +
                                  " is " + std::to_string(m.rows()) + " x " +
                                  std::to_string(m.cols()) + ", expected " +
                                  std::to_string(norm.dim()) + " x " + std::to_string(cols));
    }
    const Eigen::MatrixXd n = norm.Normalize(m);
    out.col(static_cast<Eigen::Index>(b)) =
        Eigen::Map<const Eigen::VectorXd>(n.data(), n.size()).cast<float>();
  }
  return out;
}

/// Columns per shard below which a forward pass is not split: each shard streams all the
/// network's weights, so a shard narrower than one register block of columns (8 on
/// AVX-512) costs nearly what the whole batch does.
constexpr Eigen::Index kMinShardColumns = 8;

/// A hook-free sampling run is split into ceil(B / kRunShardColumns) shards (at most the
/// thread budget): a batch of 9 to 16 into two. Its one fork-join per run costs nothing
/// next to a run, so shards narrower than a register block still pay off there.
constexpr Eigen::Index kRunShardColumns = 8;

/// Threads a batch may be split across on the calling thread: its OpenMP budget
/// (omp_get_max_threads: OMP_NUM_THREADS, omp_set_num_threads; 1 inside a WorkerPool
/// share), and 1 inside an OpenMP parallel region.
int ThreadBudget() { return omp_in_parallel() ? 1 : std::max(1, omp_get_max_threads()); }

/// Sets the calling thread's OpenMP budget to one thread for its scope, so the matrix
/// products of a batch computed on the caller do not start threads of their own.
class OneThreadScope {
 public:
  OneThreadScope() : before_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThreadScope() { omp_set_num_threads(before_); }
  OneThreadScope(const OneThreadScope&) = delete;
  OneThreadScope& operator=(const OneThreadScope&) = delete;

 private:
  const int before_;
};

}  // namespace

namespace internal {

/// A policy's column pool, started at the first batch that is split and kept for the
/// policy's life. Thread-safe.
struct PolicyThreads {
  std::mutex mu;
  std::unique_ptr<WorkerPool> pool;
  std::atomic<int64_t> parallel_evaluations{0};

  /// The pool, started with at least `shares` - 1 workers (one per further core).
  WorkerPool* Get(int shares) {
    std::lock_guard<std::mutex> lock(mu);
    if (!pool) pool = std::make_unique<WorkerPool>(std::max(shares, omp_get_num_procs()) - 1);
    return pool.get();
  }
};

}  // namespace internal

namespace {

/// net.Forward on column shards of the batch, share s on thread s of `pool` (share 0 on
/// the caller), each with its own tape so repeated calls reuse buffers. The network's
/// float kernels compute every column as in a batch of one, so a column's result is
/// independent of the split and of the batch; a batch is split by columns only, never
/// inside a reduction. When the pool is busy with another caller's batch the whole batch
/// runs on the caller, with the same bits.
class ShardedForward {
 public:
  ShardedForward(const Denoiser& net, const Matrix& obs, internal::PolicyThreads* threads)
      : net_(net), obs_(obs), threads_(threads) {
    const Eigen::Index batch = obs.cols();
    shards_ = static_cast<int>(std::clamp<Eigen::Index>(batch / kMinShardColumns, 1, ThreadBudget()));
    if (shards_ > 1) {
      pool_ = threads_->Get(shards_);
      shards_ = std::min(shards_, pool_->size());
    }
    for (int s = 0; s < shards_; ++s) {
      tapes_.push_back(net.NewTape());
      parts_.emplace_back();
    }
    shard_ = [this](int s) { RunShard(s); };
  }
  ShardedForward(const ShardedForward&) = delete;
  ShardedForward& operator=(const ShardedForward&) = delete;

  void operator()(const Matrix& x, const Vector& level, Matrix* out) {
    if (shards_ == 1) {
      net_.Forward(x, obs_, level, out, tapes_[0].get());
      return;
    }
    out->resize(x.rows(), x.cols());
    x_ = &x;
    level_ = &level;
    out_ = out;
    if (pool_->TryRun(shards_, shard_)) {
      threads_->parallel_evaluations.fetch_add(1, std::memory_order_relaxed);
    } else {
      const OneThreadScope one_thread;
      net_.Forward(x, obs_, level, out, tapes_[0].get());
    }
  }

 private:
  void RunShard(int s) {
    const Eigen::Index batch = x_->cols();
    const Eigen::Index begin = batch * s / shards_, n = batch * (s + 1) / shards_ - begin;
    Matrix& part = parts_[static_cast<size_t>(s)];
    net_.Forward(x_->middleCols(begin, n), obs_.middleCols(begin, n), level_->segment(begin, n),
                 &part, tapes_[static_cast<size_t>(s)].get());
    out_->middleCols(begin, n) = part;
  }

  const Denoiser& net_;
  const Matrix& obs_;
  internal::PolicyThreads* threads_;
  WorkerPool* pool_ = nullptr;
  int shards_ = 1;
  std::vector<std::unique_ptr<Denoiser::Tape>> tapes_;
  std::vector<Matrix> parts_;
  std::function<void(int)> shard_;
  // The evaluation in progress.
  const Matrix* x_ = nullptr;
  const Vector* level_ = nullptr;
  Matrix* out_ = nullptr;
};

bool SameTraining(const std::string& a, const std::string& b) {
  const auto discrete = [](const std::string& s) { return s == "ddpm" || s == "ddim"; };
  return a == b || (discrete(a) && discrete(b));
}

}  // namespace

Policy::Policy(const PolicyConfig& config, Normalizer obs_normalizer, Normalizer action_normalizer,
               std::unique_ptr<Denoiser> network)
    : config_(config),
      obs_normalizer_(std::move(obs_normalizer)),
      action_normalizer_(std::move(action_normalizer)),
      network_(std::move(network)),
      scheduler_(MakeScheduler(config.scheduler)),
      threads_(std::make_unique<internal::PolicyThreads>()) {
  const DenoiserShape shape = ShapeOf(config_);
  if (!network_ || network_->shape().sample_dim() != shape.sample_dim() ||
      network_->shape().cond_dim() != shape.cond_dim()) {
    throw std::invalid_argument("Policy: network does not match the config's shape");
  }
  if (config_.relative_actions() &&
      (config_.action_reference_row < 0 || config_.action_reference_dim < 1)) {
    throw std::invalid_argument("Policy: policy.action_reference '" + config_.action_reference +
                                "' has no resolved rows (action_reference_row / _dim)");
  }
  if (config_.relative_actions() &&
      (config_.action_reference_row + config_.action_reference_dim > config_.obs_dim ||
       config_.action_reference_dim > config_.action_dim)) {
    throw std::invalid_argument(
        "Policy: action reference rows " + std::to_string(config_.action_reference_row) + ".." +
        std::to_string(config_.action_reference_row + config_.action_reference_dim - 1) +
        " do not fit " + std::to_string(config_.obs_dim) + " observation rows and " +
        std::to_string(config_.action_dim) + " action dims");
  }
  if (obs_normalizer_.dim() != config_.obs_dim || action_normalizer_.dim() != config_.action_dim) {
    throw std::invalid_argument("Policy: normalizers have " + std::to_string(obs_normalizer_.dim()) +
                                " obs / " + std::to_string(action_normalizer_.dim()) +
                                " action dims, config says " + std::to_string(config_.obs_dim) +
                                " / " + std::to_string(config_.action_dim));
  }
}

Policy::~Policy() = default;
Policy::Policy(Policy&&) noexcept = default;
Policy& Policy::operator=(Policy&&) noexcept = default;

int64_t Policy::parallel_evaluations() const {
  return threads_ ? threads_->parallel_evaluations.load(std::memory_order_relaxed) : 0;
}

Policy Policy::Load(const std::string& path, bool use_ema) {
  Checkpoint ckpt = LoadCheckpoint(path);
  const PolicyConfig& pc = ckpt.config.policy;
  auto network = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  network->mutable_params() = use_ema ? ckpt.ema : ckpt.params;
  return Policy(pc, std::move(ckpt.obs_normalizer), std::move(ckpt.action_normalizer),
                std::move(network));
}

void Policy::SetScheduler(const SchedulerConfig& config) {
  if (!SameTraining(config.type, config_.scheduler.type)) {
    throw std::invalid_argument("Policy: a model trained for '" + config_.scheduler.type +
                                "' cannot sample with '" + config.type + "'");
  }
  PolicyConfig updated = config_;
  updated.scheduler = config;
  CheckPolicyConfig(updated);
  scheduler_ = MakeScheduler(config);
  config_ = updated;
}

std::vector<Eigen::MatrixXd> Policy::Sample(const std::vector<Eigen::MatrixXd>& obs,
                                            const std::vector<uint64_t>& seeds,
                                            const SampleOptions& options, StepHook* hook) const {
  return UnnormalizeChunks(SampleNormalized(NormalizeObs(obs), seeds, options, hook), obs);
}

Matrix Policy::SampleNormalized(const Matrix& obs, const std::vector<uint64_t>& seeds,
                                const SampleOptions& options, StepHook* hook) const {
  if (static_cast<size_t>(obs.cols()) != seeds.size()) {
    throw std::invalid_argument("Policy: " + std::to_string(obs.cols()) + " observations but " +
                                std::to_string(seeds.size()) + " seeds");
  }
  const Eigen::Index history_rows = static_cast<Eigen::Index>(config_.obs_dim) * config_.obs_horizon;
  if (obs.rows() != history_rows) {
    throw std::invalid_argument("Policy: observation histories have " + std::to_string(obs.rows()) +
                                " rows, expected " + std::to_string(history_rows));
  }
  const int dim = network_->shape().sample_dim();
  if (hook == nullptr) {
    Matrix split;
    if (SampleSplit(obs, seeds, options, &split)) return split;
  }
  std::vector<Rng> rngs;
  rngs.reserve(seeds.size());
  for (uint64_t s : seeds) rngs.emplace_back(s);
  if (!config_.inpaints_obs()) {
    ShardedForward forward(*network_, obs, threads_.get());
    const ModelFn model = [&forward](const Matrix& x, const Vector& level, Matrix* out) {
      forward(x, level, out);
    };
    return scheduler_->Sample(model, dim, &rngs, options, hook);
  }
  // An unconditioned network: the observed steps are written into every input it sees
  // and into the sample the hooks see, then into the result.
  const Matrix no_cond(0, obs.cols());
  const ObservationInpainting inpainting(config_.action_dim, config_.obs_dim,
                                         config_.obs_horizon, obs);
  ShardedForward forward(*network_, no_cond, threads_.get());
  Matrix input;
  const ModelFn model = [&](const Matrix& x, const Vector& level, Matrix* out) {
    input = x;
    inpainting.Apply(&input);
    forward(input, level, out);
  };
  InpaintingHook inpainting_hook(&inpainting, hook);
  Matrix traj = scheduler_->Sample(model, dim, &rngs, options, &inpainting_hook);
  inpainting.Apply(&traj);
  return traj;
}

bool Policy::SampleSplit(const Matrix& obs, const std::vector<uint64_t>& seeds,
                         const SampleOptions& options, Matrix* out) const {
  const Eigen::Index batch = obs.cols();
  int shards = static_cast<int>(std::clamp<Eigen::Index>(
      (batch + kRunShardColumns - 1) / kRunShardColumns, 1, ThreadBudget()));
  if (shards <= 1) return false;
  WorkerPool* pool = threads_->Get(shards);
  shards = std::min(shards, pool->size());
  if (shards <= 1) return false;
  const int dim = network_->shape().sample_dim();
  // A malformed start is left to the unsplit run, which refuses it with the scheduler's
  // own message (the same with any thread count).
  if (options.initial && (options.initial->rows() != dim || options.initial->cols() != batch)) {
    return false;
  }
  out->resize(dim, batch);
  const auto run = [&](int s) {
    const Eigen::Index begin = batch * s / shards, n = batch * (s + 1) / shards - begin;
    const std::vector<uint64_t> part_seeds(seeds.begin() + begin, seeds.begin() + begin + n);
    SampleOptions part_options = options;
    Matrix part_initial;
    if (options.initial) {
      part_initial = options.initial->middleCols(begin, n);
      part_options.initial = &part_initial;
    }
    // Inside a share the thread budget is one: this call runs its columns unsplit.
    out->middleCols(begin, n) =
        SampleNormalized(obs.middleCols(begin, n), part_seeds, part_options, nullptr);
  };
  if (!pool->TryRun(shards, run)) return false;
  threads_->parallel_evaluations.fetch_add(scheduler_->evaluations(), std::memory_order_relaxed);
  return true;
}

Matrix Policy::NormalizeObs(const std::vector<Eigen::MatrixXd>& obs) const {
  return FlattenNormalized(obs, obs_normalizer_, config_.obs_horizon, "observation history");
}

Eigen::VectorXd Policy::Reference(const std::vector<Eigen::MatrixXd>& obs, size_t count,
                                  size_t b) const {
  if (obs.size() != count) {
    throw std::invalid_argument("Policy: " + std::to_string(count) + " chunks but " +
                                std::to_string(obs.size()) + " observation histories");
  }
  const Eigen::MatrixXd& o = obs[b];
  if (o.rows() != config_.obs_dim || o.cols() != config_.obs_horizon) {
    throw std::invalid_argument("Policy: observation history " + std::to_string(b) + " is " +
                                std::to_string(o.rows()) + " x " + std::to_string(o.cols()) +
                                ", expected " + std::to_string(config_.obs_dim) + " x " +
                                std::to_string(config_.obs_horizon));
  }
  if (!config_.relative_actions()) return Eigen::VectorXd();
  return o.col(config_.obs_horizon - 1).segment(config_.action_reference_row, config_.action_reference_dim);
}

Matrix Policy::NormalizeChunks(const std::vector<Eigen::MatrixXd>& chunks,
                               const std::vector<Eigen::MatrixXd>& obs) const {
  for (size_t b = 0; b < chunks.size(); ++b) (void)Reference(obs, chunks.size(), b);
  if (!config_.relative_actions()) {
    return FlattenNormalized(chunks, action_normalizer_, config_.horizon, "chunk");
  }
  std::vector<Eigen::MatrixXd> relative = chunks;
  for (size_t b = 0; b < relative.size(); ++b) {
    if (relative[b].rows() != config_.action_dim) continue;  // FlattenNormalized names it
    relative[b].topRows(config_.action_reference_dim).colwise() -= Reference(obs, chunks.size(), b);
  }
  return FlattenNormalized(relative, action_normalizer_, config_.horizon, "chunk");
}

std::vector<Eigen::MatrixXd> Policy::UnnormalizeChunks(const Matrix& chunks,
                                                       const std::vector<Eigen::MatrixXd>& obs) const {
  return UnnormalizeChunkRows(ActionRows(chunks), obs);
}

Matrix Policy::ActionRows(const Matrix& traj) const {
  const int a = config_.action_dim, d = config_.step_dim(), h = config_.horizon;
  const Eigen::Index rows = traj.rows();
  if (rows == static_cast<Eigen::Index>(a) * h) return traj;
  if (rows != static_cast<Eigen::Index>(d) * h) {
    throw std::invalid_argument("Policy: chunks have " + std::to_string(rows) + " rows, expected " +
                                std::to_string(a * h) +
                                (d != a ? " (actions) or " + std::to_string(d * h) + " (trajectories)"
                                        : std::string()));
  }
  Matrix out(static_cast<Eigen::Index>(a) * h, traj.cols());
  for (int k = 0; k < h; ++k) {
    out.middleRows(static_cast<Eigen::Index>(k) * a, a) =
        traj.middleRows(static_cast<Eigen::Index>(k) * d, a);
  }
  return out;
}

std::vector<Eigen::MatrixXd> Policy::UnnormalizeChunkRows(
    const Matrix& chunks, const std::vector<Eigen::MatrixXd>& obs) const {
  const int a = config_.action_dim, h = config_.horizon;
  const size_t n = static_cast<size_t>(chunks.cols());
  for (size_t b = 0; b < n; ++b) (void)Reference(obs, n, b);
  std::vector<Eigen::MatrixXd> out;
  out.reserve(n);
  for (Eigen::Index b = 0; b < chunks.cols(); ++b) {
    const Eigen::MatrixXd flat = chunks.col(b).cast<double>();
    out.push_back(action_normalizer_.Unnormalize(Eigen::Map<const Eigen::MatrixXd>(flat.data(), a, h)));
    if (config_.relative_actions()) {
      out.back().topRows(config_.action_reference_dim).colwise() +=
          Reference(obs, n, static_cast<size_t>(b));
    }
  }
  return out;
}

}  // namespace sgad
