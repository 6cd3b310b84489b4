#pragma once

// The Slurm settings of a rollout sweep (`slurm.*` keys of the rollout config): how
// `sgad-rollout --slurm` cuts the sweep into array tasks and what it asks the cluster
// for. Plain data with in-class defaults, dependency-free apart from the config library.

#include <string>
#include <vector>

#include "common/config/config.h"

namespace sgad {

/// Options of a sweep submitted to Slurm. Plain data; thread-safe to read.
struct SlurmConfig {
  /// Episodes per shard: each array task runs one configuration on this many
  /// consecutive seeds (the last shard of a configuration may be shorter).
  int shard_episodes = 10;
  /// The partition (`--partition`); empty: the cluster's default.
  std::string partition;
  /// The account charged (`--account`); empty: the user's default.
  std::string account;
  /// Wall-time limit of each shard (`--time`), in a form Slurm accepts: minutes, MM:SS,
  /// HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS.
  std::string time = "02:00:00";
  /// Wall-time limit of the merge job, in the same forms.
  std::string merge_time = "00:30:00";
  /// CPUs per shard (`--cpus-per-task`); 0: sims + 1 (the simulators and the policy).
  int cpus_per_task = 0;
  /// Shards running at once (the array's `%N`); 0: as many as the cluster allows.
  int max_parallel = 0;
  /// The job name (`--job-name`); the merge job gets "-merge" appended.
  std::string job_name = "sgad-rollout";
  /// Extra `#SBATCH` options, one per entry, each starting with '-', e.g. "--mem=4G" or
  /// "--qos=short"; given to the shards and the merge job alike.
  std::vector<std::string> extra;
  /// How a shard's processes talk on their node: "auto" (a private network namespace,
  /// `unshare -n` as root or `unshare -rn` through a user namespace; when neither is
  /// allowed, udpm ttl=0 on the node's own network on a port of the job's, and the shard's
  /// log says so), "netns" (a private namespace or fail) or "host" (always ttl=0 on the
  /// node, on a port of the job's).
  std::string network = "auto";
  /// Shell commands the merge job runs after a successful merge, in order (e.g. the
  /// paper's plots and report), one line each.
  std::vector<std::string> then;
  /// Job ids the merge job also waits for (afterok), besides the sweep's own shards.
  std::vector<std::string> merge_after;

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("shard_episodes", shard_episodes, InRange(1, 1000000));
    a.Field("partition", partition);
    a.Field("account", account);
    a.Field("time", time);
    a.Field("merge_time", merge_time);
    a.Field("cpus_per_task", cpus_per_task, InRange(0, 4096));
    a.Field("max_parallel", max_parallel, InRange(0, 1000000));
    a.Field("job_name", job_name);
    a.Field("extra", extra);
    a.Field("network", network, OneOf({"auto", "netns", "host"}));
    a.Field("then", then);
    a.Field("merge_after", merge_after);
  }
};

}  // namespace sgad
