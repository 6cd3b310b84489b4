#pragma once

// Policy checkpoints in HDF5. The layout (docs/checkpoint.md):
//
//   /                      attrs: format = "sgad-policy-checkpoint", schema_version (int),
//                                 config (YAML of the full TrainingRunConfig)
//   /normalizer/{obs,action}/{min,max,scale,offset}   float64 (dim,)
//   /params/<layer path>   float32, (out, in) for weights, (n,) for biases
//   /ema/<layer path>      the EMA weights, same names and shapes
//   /train_state           optional, attrs: step; /train_state/adam_{m,v}/<layer path>
//
// Matrices are written row-major as numpy expects (weight[i, j] multiplies input j).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/isolate/isolate.h"
#include "model/normalizer.h"
#include "model/parameters.h"
#include "model/policy_config.h"

namespace sgad {

/// The current checkpoint schema version; loading rejects any other.
inline constexpr int kCheckpointSchemaVersion = 1;

/// A checkpoint that cannot be written or read: missing, truncated, foreign, or with a
/// tensor of the wrong shape. The message names the file and the offending item.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Optimizer state for resuming training.
struct TrainState {
  int64_t step = 0;  ///< optimizer steps done
  Vector adam_m;     ///< AdamW first moments (flat, network layout)
  Vector adam_v;     ///< AdamW second moments
};

/// Everything a checkpoint holds.
struct Checkpoint {
  TrainingRunConfig config;      ///< full effective config (policy dims resolved)
  Normalizer obs_normalizer;     ///< O dims
  Normalizer action_normalizer;  ///< A dims
  Vector params;                 ///< raw weights, flat in the network's layout
  Vector ema;                    ///< EMA weights, same layout
  std::optional<TrainState> train_state;  ///< present in training checkpoints
};

/// Writes `ckpt` to `path` atomically (a temporary file renamed over it). The network
/// layout is rebuilt from ckpt.config and must match the vectors' sizes.
/// Not thread-safe with other HDF5 use in the process. Throws CheckpointError.
void SaveCheckpoint(const std::string& path, const Checkpoint& ckpt);

/// Reads a checkpoint, checking the format, schema version, config and the shape of
/// every tensor against the network the config describes. The file is parsed in an
/// isolated child process (common/isolate), so a damaged or crafted file that crashes or
/// hangs libhdf5 becomes a CheckpointError here; what comes back is checked again. Never
/// prints HDF5 error stacks. Not thread-safe with other HDF5 use in the process. Throws
/// CheckpointError. `limits` bound the child (time, memory, size of what it sends back).
Checkpoint LoadCheckpoint(const std::string& path, const IsolationLimits& limits = {});

}  // namespace sgad
