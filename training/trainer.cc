#include "training/trainer.h"

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace sgad {
namespace {

// Stream ids of the trainer's random generators (combined with train.seed).
constexpr uint64_t kShuffleStream = 1ULL << 40;
constexpr uint64_t kNoiseStream = 2ULL << 40;
constexpr uint64_t kValStream = 3ULL << 40;

void ResolveDim(int* configured, int from_data, const char* key) {
  if (*configured != 0 && *configured != from_data) {
    throw ConfigError(fmt::format("<config>: key 'policy.{}': {} but the dataset has {}", key,
                                  *configured, from_data));
  }
  *configured = from_data;
}

/// The rows of policy.action_reference in the dataset's observations, written into the
/// config (a set value must agree); none for absolute actions.
ActionReference ResolveReference(PolicyConfig* pc, const EpisodeDataset& data) {
  if (!pc->relative_actions()) return {};
  if (data.obs_key_dims.size() != pc->obs_keys.size()) {
    throw ConfigError(fmt::format(
        "<config>: key 'policy.action_reference': the dataset's observations are not split by "
        "key ({} key widths for {} keys)", data.obs_key_dims.size(), pc->obs_keys.size()));
  }
  ActionReference ref;
  for (size_t i = 0; i < pc->obs_keys.size(); ++i) {
    if (pc->obs_keys[i] == pc->action_reference) {
      ref.dim = data.obs_key_dims[i];
      break;
    }
    ref.row += data.obs_key_dims[i];
  }
  if (ref.dim < 1) {
    throw ConfigError(fmt::format("<config>: key 'policy.action_reference': obs/{} has no columns "
                                  "in the dataset", pc->action_reference));
  }
  if (ref.dim > pc->action_dim) {
    throw ConfigError(fmt::format("<config>: key 'policy.action_reference': obs/{} is {} wide, "
                                  "wider than the {} action dims", pc->action_reference, ref.dim,
                                  pc->action_dim));
  }
  if ((pc->action_reference_row != -1 && pc->action_reference_row != ref.row) ||
      (pc->action_reference_dim != 0 && pc->action_reference_dim != ref.dim)) {
    throw ConfigError(fmt::format(
        "<config>: key 'policy.action_reference_row': the config sets row {} and width {} (-1 / 0: "
        "unset) but obs/{} is at row {} with width {} in the dataset", pc->action_reference_row,
        pc->action_reference_dim, pc->action_reference, ref.row, ref.dim));
  }
  pc->action_reference_row = ref.row;
  pc->action_reference_dim = ref.dim;
  CheckPolicyConfig(*pc);
  return ref;
}

}  // namespace

Trainer::Trainer(const TrainingRunConfig& config, const EpisodeDataset& data) : config_(config) {
  data.Validate();
  PolicyConfig& pc = config_.policy;
  ResolveDim(&pc.obs_dim, data.obs_dim(), "obs_dim");
  ResolveDim(&pc.action_dim, data.action_dim(), "action_dim");
  CheckPolicyConfig(pc);
  const ActionReference ref = ResolveReference(&pc, data);
  ValidateConfig(config_.train);
  CheckFitsInMemory(pc, config_.train.batch_size, "train.batch_size");

  const TrainConfig& tc = config_.train;
  auto [train_ids, val_ids] = SplitEpisodes(static_cast<int>(data.episodes.size()), tc.val_ratio,
                                            static_cast<uint64_t>(tc.seed));
  obs_norm_ = Normalizer::Fit(data.StackObs(train_ids), tc.obs_min_range);
  const int pad_before = pc.obs_horizon - 1, pad_after = pc.action_horizon - 1;
  action_norm_ = Normalizer::Fit(data.StackActions(train_ids));
  train_ = std::make_unique<SequenceWindows>(data, train_ids, pc.horizon, pc.obs_horizon, pad_before,
                                             pad_after, obs_norm_, action_norm_, ref);
  if (train_->size() == 0) {
    throw DatasetError(fmt::format("no training windows: episodes are shorter than horizon {} "
                                   "minus padding", pc.horizon));
  }
  if (ref.dim > 0) {
    // Relative actions: the normalizer is fitted to the windows' offsets instead.
    action_norm_ = FitRelativeActions(data, train_ids, pc.horizon, pc.obs_horizon, pad_before,
                                      pad_after, ref);
    train_ = std::make_unique<SequenceWindows>(data, train_ids, pc.horizon, pc.obs_horizon,
                                               pad_before, pad_after, obs_norm_, action_norm_, ref);
  }
  if (!val_ids.empty()) {
    val_ = std::make_unique<SequenceWindows>(data, val_ids, pc.horizon, pc.obs_horizon, pad_before,
                                             pad_after, obs_norm_, action_norm_, ref);
    if (val_->size() == 0) val_.reset();
  }
  learner_ = std::make_unique<Learner>(pc, tc);
}

Trainer::~Trainer() = default;

int64_t Trainer::step() const { return learner_->optimizer().step(); }

std::vector<int64_t> Trainer::BatchIndices(int64_t step) {
  // Sample g = step * B + j of the endless stream is position g % n of epoch g / n's
  // permutation, so a batch depends only on the seed and the step.
  const int64_t n = train_->size(), batch = config_.train.batch_size;
  std::vector<int64_t> out(static_cast<size_t>(batch));
  for (int64_t j = 0; j < batch; ++j) {
    const int64_t g = step * batch + j;
    const int64_t epoch = g / n;
    if (epoch != cached_epoch_) {
      permutation_.resize(static_cast<size_t>(n));
      for (int64_t i = 0; i < n; ++i) permutation_[static_cast<size_t>(i)] = i;
      Rng rng(static_cast<uint64_t>(config_.train.seed), kShuffleStream + static_cast<uint64_t>(epoch));
      for (int64_t i = n - 1; i > 0; --i) {
        std::swap(permutation_[static_cast<size_t>(i)],
                  permutation_[static_cast<size_t>(rng.UniformInt(i + 1))]);
      }
      cached_epoch_ = epoch;
    }
    out[static_cast<size_t>(j)] = permutation_[static_cast<size_t>(g % n)];
  }
  return out;
}

void Trainer::GatherBatch(const SequenceWindows& windows, const std::vector<int64_t>& indices,
                          Matrix* obs, Matrix* x0) const {
  if (config_.policy.predict_obs) {
    windows.GatherTrajectories(indices, obs, x0);
  } else {
    windows.Gather(indices, obs, x0);
  }
}

double Trainer::Step() {
  const TrainConfig& tc = config_.train;
  const int64_t s = step();
  Matrix obs, actions;
  GatherBatch(*train_, BatchIndices(s), &obs, &actions);
  Rng rng(static_cast<uint64_t>(tc.seed), kNoiseStream + static_cast<uint64_t>(s));
  const double lr = CosineWarmupLr(tc.optimizer.lr, s, tc.warmup_steps, tc.num_steps);
  return learner_->Step(actions, obs, lr, rng);
}

double Trainer::ValidationLoss() {
  const SequenceWindows& windows = val_ ? *val_ : *train_;
  const TrainConfig& tc = config_.train;
  // Evaluate the EMA weights on the first val_batches * B windows (cycled).
  Vector saved = learner_->network().params();
  learner_->network().mutable_params() = learner_->ema().values();
  double total = 0;
  Matrix obs, actions;
  std::vector<int64_t> indices(static_cast<size_t>(tc.batch_size));
  for (int b = 0; b < tc.val_batches; ++b) {
    for (int64_t j = 0; j < tc.batch_size; ++j) {
      indices[static_cast<size_t>(j)] = (b * tc.batch_size + j) % windows.size();
    }
    GatherBatch(windows, indices, &obs, &actions);
    Rng rng(static_cast<uint64_t>(tc.seed), kValStream + static_cast<uint64_t>(b));
    total += learner_->Loss(actions, obs, rng);
  }
  learner_->network().mutable_params() = std::move(saved);
  return total / tc.val_batches;
}

Checkpoint Trainer::MakeCheckpoint() const {
  Checkpoint c;
  c.config = config_;
  c.obs_normalizer = obs_norm_;
  c.action_normalizer = action_norm_;
  c.params = learner_->network().params();
  c.ema = learner_->ema().values();
  c.train_state = TrainState{step(), learner_->optimizer().m(), learner_->optimizer().v()};
  return c;
}

void Trainer::Resume(const Checkpoint& ckpt) {
  if (ConfigToYaml(ckpt.config.policy) != ConfigToYaml(config_.policy)) {
    throw CheckpointError("resume: the checkpoint's policy config differs from this run's");
  }
  if (!ckpt.train_state) throw CheckpointError("resume: the checkpoint has no training state");
  if (ckpt.obs_normalizer.dim() != obs_norm_.dim() ||
      ckpt.action_normalizer.dim() != action_norm_.dim()) {
    throw CheckpointError("resume: normalizer dims differ from the dataset's");
  }
  obs_norm_ = ckpt.obs_normalizer;
  action_norm_ = ckpt.action_normalizer;
  learner_->network().mutable_params() = ckpt.params;
  learner_->ema().Restore(ckpt.ema);
  learner_->optimizer().Restore(ckpt.train_state->step, ckpt.train_state->adam_m,
                                ckpt.train_state->adam_v);
}

void Trainer::Run(const std::string& out_path,
                  const std::function<void(const TrainProgress&)>& progress, int64_t stop_at) {
  const TrainConfig& tc = config_.train;
  if (stop_at < 0 || stop_at > tc.num_steps) {
    throw std::invalid_argument("stop step " + std::to_string(stop_at) + " is outside [0, train.num_steps = " +
                                std::to_string(tc.num_steps) + "]");
  }
  const int64_t end = stop_at > 0 ? stop_at : tc.num_steps;
  const auto start = std::chrono::steady_clock::now();
  const int64_t first = step();
  while (step() < end) {
    TrainProgress p;
    p.lr = CosineWarmupLr(tc.optimizer.lr, step(), tc.warmup_steps, tc.num_steps);
    p.loss = Step();
    p.step = step();
    p.num_steps = end;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    p.steps_per_s = elapsed > 0 ? static_cast<double>(p.step - first) / elapsed : 0.0;
    p.eta_s = p.steps_per_s > 0 ? static_cast<double>(end - p.step) / p.steps_per_s : 0.0;
    if (tc.val_every > 0 && (p.step % tc.val_every == 0 || p.step == tc.num_steps)) {
      p.val_loss = ValidationLoss();
    }
    const bool last = p.step == end;
    if (!out_path.empty() && (last || (tc.checkpoint_every > 0 && p.step % tc.checkpoint_every == 0))) {
      SaveCheckpoint(out_path, MakeCheckpoint());
      p.checkpointed = true;
    }
    if (progress) progress(p);
  }
}

}  // namespace sgad
