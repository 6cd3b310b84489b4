#pragma once

// Demonstration generation: roll out a task's scripted expert for many seeded episodes,
// keep the successful ones, and write them as a robomimic HDF5 dataset.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "simulator/expert.h"
#include "simulator/task.h"
#include "simulator/task_config.h"

namespace sgad {

/// What sgad-demos does. Plain data.
struct DemosConfig {
  std::string task = "push_t";    ///< registry name
  int episodes = 100;             ///< episodes attempted
  int64_t seed = 1;               ///< base seed; episode i derives its seeds from (seed, i)
  std::string out;                ///< output HDF5 path; empty: roll out but write nothing
  double valid_fraction = 0.1;    ///< share of kept demos listed in mask/valid
  TaskConfig task_config;         ///< drift, horizon and control
  ExpertConfig expert;            ///< variance level and mode balance
  /// Noise injected into the executed actions (DART-style; sigma a fraction of each
  /// action dimension's half-range, as the simulator's inference-time noise): the task
  /// steps with the expert's action plus noise, while the dataset records the expert's
  /// own clipped action, so a policy trained on it sees states off the expert's path
  /// labelled with the expert's correction. Type "none" (the default): none. Drawn per
  /// episode from a seed of its own.
  ActionNoiseConfig action_noise;

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("task", task);
    a.Field("episodes", episodes, InRange(1, 100000000));
    a.Field("seed", seed);
    a.Field("out", out);
    a.Field("valid_fraction", valid_fraction, InRange(0.0, 0.9));
    a.Field("task_config", task_config);
    a.Field("expert", expert);
    a.Field("action_noise", action_noise);
  }
};

/// Outcome of a demo run.
struct DemosSummary {
  std::string task;                    ///< registry name
  int attempted = 0;                   ///< episodes rolled out
  int succeeded = 0;                   ///< episodes kept (success)
  double mean_score = 0.0;             ///< mean Task::Score() over all attempted episodes
  std::map<std::string, int> modes;    ///< behaviour mode -> count, over kept episodes
  double mean_length = 0.0;            ///< mean control steps of the kept episodes
  /// For staged tasks (Task::NumStages() > 0): entry k-1 counts the attempted episodes
  /// that completed at least k stages; empty otherwise.
  std::vector<int> stages_at_least;

  /// succeeded / attempted.
  double SuccessRate() const { return attempted > 0 ? double(succeeded) / attempted : 0.0; }
  /// One-line JSON: task, attempted, succeeded, success_rate, its 95% Wilson interval,
  /// mean_score, mean_length, modes and min_mode_share, and for staged tasks p1..pN (the
  /// share of attempted episodes completing at least k stages).
  std::string Json() const;
};

/// Called after each episode with (episodes done, succeeded so far, total).
using DemosProgress = std::function<void(int, int, int)>;

/// Derives an independent 64-bit seed for stream `stream` of episode `index` from
/// `base` (SplitMix64 mixing). Thread-safe.
uint64_t DeriveSeed(uint64_t base, uint64_t index, uint64_t stream);

/// Runs the demo generation described by `config`, writing `config.out` (if set) with
/// the kept episodes, env_args, mask/train and mask/valid, the attributes "mode"
/// (string) and "seed" (uint64, the task seed) per demo, and on `data` "generator" and,
/// for experts with a variance knob only, "expert_variance", and with action noise,
/// "action_noise" (its type), "action_noise_sigma" and, for correlated noise,
/// "action_noise_correlation" (doubles). Throws on bad config or I/O
/// errors. Not thread-safe.
DemosSummary GenerateDemos(const DemosConfig& config, const DemosProgress& progress = {});

}  // namespace sgad
