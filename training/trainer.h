#pragma once

// The training loop over an in-memory dataset: normalizers fitted on the training
// episodes, Diffusion Policy windows, a seeded episode split, seeded shuffling, cosine LR
// with warm-up, EMA, periodic validation and checkpoints, and resuming.
//
// Determinism: the batch of step s and its noise depend only on (train.seed, s), so a
// run resumed from a checkpoint continues exactly as the uninterrupted run would.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/checkpoint.h"
#include "training/dataset.h"
#include "training/learner.h"
#include "model/normalizer.h"
#include "model/policy_config.h"

namespace sgad {

/// A snapshot of training progress, reported after every step.
struct TrainProgress {
  int64_t step = 0;          ///< steps done
  int64_t num_steps = 0;     ///< steps in the run
  double loss = 0;           ///< this step's training loss
  double lr = 0;             ///< this step's learning rate
  double steps_per_s = 0;    ///< since Run() started
  double eta_s = 0;          ///< estimated seconds left
  std::optional<double> val_loss;  ///< set on steps with a validation pass
  bool checkpointed = false;       ///< a checkpoint was written after this step
};

/// Trains one policy. Not thread-safe (it parallelizes internally).
class Trainer {
 public:
  /// Validates `data` (DatasetError), resolves obs_dim/action_dim from it (a set value
  /// must agree), checks the config (ConfigError), splits and windows the episodes.
  Trainer(const TrainingRunConfig& config, const EpisodeDataset& data);
  ~Trainer();

  /// Continues from a training checkpoint of the same policy config: restores weights,
  /// EMA, optimizer state, step and normalizers. Throws CheckpointError on a mismatch.
  void Resume(const Checkpoint& ckpt);

  /// Trains up to train.num_steps, or only up to step `stop_at` if it is > 0 (the
  /// learning-rate schedule still spans train.num_steps, so resuming later continues the
  /// same run), writing `out_path` every checkpoint_every steps and at the end (an empty
  /// path writes nothing). `progress` (may be empty) is called after every step.
  /// Throws std::invalid_argument if stop_at is outside [0, train.num_steps].
  void Run(const std::string& out_path, const std::function<void(const TrainProgress&)>& progress = {},
           int64_t stop_at = 0);

  /// One optimization step; returns its loss.
  double Step();
  /// Mean loss of the EMA weights on the fixed validation batches (the training windows
  /// when there is no validation split), with fixed noise so values are comparable.
  double ValidationLoss();
  /// A checkpoint of the current state, with the training state.
  Checkpoint MakeCheckpoint() const;

  /// The effective config (dims resolved).
  const TrainingRunConfig& config() const { return config_; }
  /// Steps done.
  int64_t step() const;
  /// Training and validation windows.
  int64_t num_train_windows() const { return train_->size(); }
  /// See num_train_windows(); 0 without a validation split.
  int64_t num_val_windows() const { return val_ ? val_->size() : 0; }
  /// The learner (network, optimizer, EMA).
  Learner& learner() { return *learner_; }

 private:
  /// The window indices of step `step`'s batch.
  std::vector<int64_t> BatchIndices(int64_t step);
  /// The batch of `indices`: histories and clean trajectories as the policy predicts them.
  void GatherBatch(const SequenceWindows& windows, const std::vector<int64_t>& indices,
                   Matrix* obs, Matrix* x0) const;

  TrainingRunConfig config_;
  Normalizer obs_norm_, action_norm_;
  std::unique_ptr<SequenceWindows> train_, val_;
  std::unique_ptr<Learner> learner_;
  int64_t cached_epoch_ = -1;
  std::vector<int64_t> permutation_;
};

}  // namespace sgad
