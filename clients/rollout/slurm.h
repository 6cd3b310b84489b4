#pragma once

// Rollout sweeps as Slurm array jobs. A sweep is cut into shards (one configuration x a
// range of consecutive episode seeds); each shard is one array task that runs the local
// sweep machinery (RunRollout: its own policy service, simulators and optional logger,
// inside a private network namespace on its node) into its own folder under
// <out_dir>/shards/. A dependent merge job (afterok) then lays the shards' episodes out
// in <out_dir>/episodes.jsonl and results.jsonl as a local run does.
//
// Episode j of a configuration has seed `seed + j` whatever the shard size, and the policy
// draws its noise from the episode's seed, so a merged lockstep sweep has bit for bit the
// episodes of the local run. Shards whose seeds are all logged already (in the sweep's
// episodes.jsonl or in any shard folder, with the same run label and configuration hash)
// are skipped when the sweep is submitted again.
//
// Files of a submission, all under <out_dir>:
//   slurm/sweep.yaml          the sweep's effective config (absolute paths), read by the merge
//   slurm/<job>_array.sh      the array job's batch script
//   slurm/<job>_merge.sh      the merge job's batch script
//   slurm/merge.log           the merge job's output
//   shards/<label>/seeds_<a>-<b>/shard.yaml, slurm.log, status, episodes.jsonl, ...
//                             one shard: its config, its task's log, its exit status and
//                             its local sweep's own files

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "clients/rollout/rollout.h"

namespace sgad {

/// One array task of a sweep: a configuration and a range of its episodes.
struct SlurmShard {
  int index = 0;          ///< position in the sweep's shard plan (configuration-major)
  PlannedRun run;         ///< the configuration
  int first_episode = 0;  ///< j of its first episode (seed = config seed + j)
  int episodes = 0;       ///< how many consecutive episodes
  int64_t first_seed = 0;  ///< its first seed
  std::string dir;        ///< its folder, <out_dir>/shards/<label>/seeds_<first>-<last>

  /// "<label> seeds <first>-<last>", for messages.
  std::string Name() const;
  /// Its last seed.
  int64_t last_seed() const { return first_seed + episodes - 1; }
  /// Its task's log (what the batch script and the local sweep print).
  std::string log_path() const { return dir + "/slurm.log"; }
};

/// `config` with every path made absolute (checkpoints, policy config, key file, out_dir,
/// bin_dir, which defaults to this executable's folder), as batch jobs running elsewhere
/// need them. Thread-safe.
RolloutConfig AbsoluteConfig(const RolloutConfig& config);

/// Checks the `slurm` settings (time formats, option text that would break the batch
/// script) and that the sweep can run as shards (spawn: true). Throws ConfigError naming
/// the key.
void ValidateSlurm(const RolloutConfig& config);

/// The shards of the sweep: for each configuration in sweep order, its episodes cut into
/// runs of slurm.shard_episodes. `config` should be absolute (AbsoluteConfig). Throws as
/// PlanRuns does.
std::vector<SlurmShard> PlanShards(const RolloutConfig& config);

/// Episodes already logged for a sweep, by (run label, configuration hash) and seed.
class LoggedEpisodes {
 public:
  /// Reads <out_dir>/episodes.jsonl, then every <out_dir>/shards/*/*/episodes.jsonl (in
  /// sorted order); the first line of a (run, hash, seed) counts. Throws RolloutError on
  /// a damaged line (other than a cut-short last line).
  explicit LoggedEpisodes(const std::string& out_dir);
  /// The logged episode of `seed` of a run, or nullptr.
  const LoggedEpisode* Find(const PlannedRun& run, int64_t seed) const;
  /// True if every seed of the shard is logged.
  bool Complete(const SlurmShard& shard) const;
  /// The seeds of the shard that are logged.
  std::vector<LoggedEpisode> Of(const SlurmShard& shard) const;

 private:
  std::map<std::string, std::map<int64_t, LoggedEpisode>> by_run_;  // key: label + '\n' + hash
};

/// The batch scripts of one submission.
struct SlurmPlan {
  std::vector<SlurmShard> shards;  ///< every shard of the sweep
  std::vector<int> todo;           ///< indices (into shards) of those to run, in order
  std::string array_path, array_script;  ///< the array job (empty when nothing is to run)
  std::string merge_path, merge_script;  ///< the merge job
  std::string sweep_path;                ///< slurm/sweep.yaml
};

/// Plans a submission of `config` (absolute): which shards still have episodes to run
/// (with `resume`; without it every shard runs afresh), the array script (task i runs
/// todo[i]) and the merge script. Writes nothing. Throws ConfigError for bad settings.
SlurmPlan PlanSlurm(const RolloutConfig& config);

/// What a submission gave.
struct SlurmSubmission {
  std::string array_job;  ///< the array job's id, empty if no shard was left to run
  std::string merge_job;  ///< the merge job's id
};

/// Writes the plan's files (slurm/sweep.yaml, every shard.yaml to run, both scripts;
/// without `resume` first clears earlier shards and empties the sweep's files) and
/// submits them with `sbatch --parsable` (from PATH): the array, then the merge job with
/// --dependency=afterok on it (and on slurm.merge_after) and --kill-on-invalid-dep=yes.
/// Throws RolloutError with sbatch's output if a submission fails.
SlurmSubmission SubmitSlurm(const RolloutConfig& config, const SlurmPlan& plan);

/// The merge job: takes every configuration's episodes (each seed once, in seed order)
/// from the sweep's episodes.jsonl and the shard folders, rewrites <out_dir>/episodes.jsonl
/// (lines of other runs or hashes first, as they were, then the sweep's in sweep order)
/// and results.jsonl (other runs' lines kept, then one summary per configuration, wall_s
/// the shards' summed wall time), as a local run of the sweep leaves them. Throws
/// RolloutError naming every shard with episodes missing, with its status and log.
std::vector<RunSummary> MergeShards(const RolloutConfig& config);

/// Waits (polling squeue every `poll`) until the submission's jobs have left the queue or
/// ended, up to `timeout`; then checks every shard and the merge. Throws RolloutError
/// naming each failed or unfinished shard with its log, or the merge job's log.
void WaitSlurm(const RolloutConfig& config, const SlurmSubmission& submission,
               std::chrono::seconds timeout, std::chrono::milliseconds poll);

}  // namespace sgad
