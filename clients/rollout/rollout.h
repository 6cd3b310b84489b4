#pragma once

// sgad-rollout's library: scripted rollout sweeps over LCM. For every configuration of a
// sweep (sampler x action horizon x drift speed) it runs K seeded episodes on M
// simulator clients against a policy service, collects the episode results from the
// SGAD_EPISODE channel, and summarizes score and success with 95% intervals.
//
// The runner either starts the processes itself (one sgad-policy and M sgad-sim per
// configuration, optionally an sgad-logger), or drives simulators and a policy that are
// already running (simulators in command mode, `episodes: 0`), by RESET commands.
// Episode j of every configuration uses seed + j, and the policy draws its noise from the
// episode seed, so configurations are compared on the same initial states and a lockstep
// sweep reproduces exactly, whatever the number of simulators.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clients/rollout/slurm_config.h"
#include "common/config/config.h"
#include "common/messages/messages.h"
#include "common/stats/stats.h"
#include "common/transport/handle_guard.h"
#include "common/transport/node_link.h"
#include "common/transport/transport.h"
#include "service/samplers/sampler_config.h"

namespace sgad {

/// The configuration of one sweep.
struct RolloutConfig : NodeLink {  // lcm (also given to the processes it starts), channels
  /// Start the policy service and simulators (true), or drive running ones (false).
  bool spawn = true;
  /// Directory of sgad-policy, sgad-sim and sgad-logger; empty: this executable's.
  std::string bin_dir;
  /// Per-configuration process configs, logs, recordings and the results.
  std::string out_dir = "rollout_out";
  std::string checkpoint;       ///< spawn: the strong policy checkpoint
  std::string weak_checkpoint;  ///< spawn: the weak checkpoint for bid and contrast
  /// spawn: an sgad-policy config file the service's settings start from (optional).
  std::string policy_config;
  /// spawn: record each configuration with sgad-logger into <out_dir>/<label>.hdf5.
  bool record = false;
  std::string task = "push_t";  ///< task name (simulator/task_catalog.h)
  int sims = 2;                 ///< spawn: simulator processes run in parallel
  /// attach: client ids of the running simulators (spawn names them rollout0, ...).
  std::vector<std::string> clients;
  int episodes = 50;            ///< K: episodes per configuration
  int64_t seed = 100000;        ///< episode j uses seed + j in every configuration
  std::string clock = "lockstep";  ///< the simulators' clock
  /// The samplers compared (each a sampler config of sgad-policy).
  std::vector<SamplerConfig> samplers = {SamplerConfig{}};
  std::vector<int> action_horizons = {8};  ///< h values compared
  /// Drift speeds compared: the drift target moves this far in x and in y per control
  /// step, in task length units (PushT: mm per step). 0: static task.
  std::vector<double> drift_speeds = {0.0};
  /// Drift target when a speed is not 0; empty: the task's default target.
  std::string drift_target;
  /// Extra settings of every simulator, "key=value" as for sgad-sim --set.
  std::vector<std::string> sim_overrides;
  /// spawn: added one-way network delay between the policy (and this runner, and the
  /// logger) and the simulators, ms (0: none). The simulators then use their own LCM URL
  /// `sim_url`, and an sgad-relay started with the run forwards every message between
  /// the two URLs this much later (user space; a round trip costs twice it).
  double network_delay_ms = 0.0;
  /// spawn, with network_delay_ms: the simulators' LCM URL, udpm on a port other than
  /// lcm.url's (LCM 1.3 hears every group on its port).
  std::string sim_url;
  double ready_timeout_s = 60.0;     ///< wait this long for the processes to come up, s
  double episode_timeout_s = 600.0;  ///< fail if no episode ends for this long, s
  double command_resend_s = 1.0;     ///< re-send a RESET that was not acknowledged, s
  /// Continue the sweep in out_dir: episodes already in episodes.jsonl with the same run
  /// label, configuration hash and seed are not run again (a partial last line is dropped
  /// and the file rewritten), and results.jsonl is rewritten from all episodes. false:
  /// start afresh (both files are emptied).
  bool resume = true;
  /// How `sgad-rollout --slurm` submits this sweep (ignored by a local run).
  SlurmConfig slurm;

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("spawn", spawn);
    a.Field("bin_dir", bin_dir);
    a.Field("out_dir", out_dir);
    a.Field("checkpoint", checkpoint);
    a.Field("weak_checkpoint", weak_checkpoint);
    a.Field("policy_config", policy_config);
    a.Field("record", record);
    a.Field("task", task);
    a.Field("sims", sims, InRange(1, 256));
    a.Field("clients", clients);
    a.Field("episodes", episodes, InRange(1, 1000000));
    a.Field("seed", seed);
    a.Field("clock", clock, OneOf({"lockstep", "realtime"}));
    a.Field("samplers", samplers);
    a.Field("action_horizons", action_horizons, InRange(1, 1024));
    a.Field("drift_speeds", drift_speeds, InRange(-50.0, 50.0));
    a.Field("drift_target", drift_target);
    a.Field("sim_overrides", sim_overrides);
    a.Field("network_delay_ms", network_delay_ms, InRange(0.0, 10000.0));
    a.Field("sim_url", sim_url);
    a.Field("ready_timeout_s", ready_timeout_s, AtLeast(0.1));
    a.Field("episode_timeout_s", episode_timeout_s, AtLeast(0.1));
    a.Field("command_resend_s", command_resend_s, AtLeast(0.01));
    a.Field("resume", resume);
    a.Field("slurm", slurm);
  }
};

/// One configuration of a sweep.
struct RunSpec {
  SamplerConfig sampler;   ///< the policy's sampler
  int action_horizon = 8;  ///< h
  double drift = 0.0;      ///< drift speed per control step in x and y, task units
  /// A short unique name, e.g. "selfgad_n1_b40_h8_d1", used for files. Guided samplers
  /// whose settings other than beta differ from their defaults get one suffix per such
  /// setting, the initials of its key and its value, e.g. "_go-aligned_gi-noise_sn-1".
  std::string Label() const;
};

/// One line of episodes.jsonl as read back: the run label, the configuration hash (empty
/// in files written before hashes) and the episode.
struct LoggedEpisode {
  std::string run;          ///< RunSpec label
  std::string config_hash;  ///< ConfigHash of the run, or empty
  EpisodeOutcome episode;   ///< client, seed, steps, score, success, held and late counts
};

/// Reads episodes.jsonl at `path` (missing: none). A last line that is cut short (no
/// newline, or not JSON) is left out and `*partial` set; any other bad line throws
/// RolloutError naming the line.
std::vector<LoggedEpisode> ReadEpisodeLog(const std::string& path, bool* partial = nullptr);

/// The hash (16 hex digits, FNV-1a 64) of everything that decides a run's episodes
/// besides the seed: the task, the sampler settings, the simulator overrides, and the
/// bytes of the checkpoints and the policy config file. Throws RolloutError if a file
/// cannot be read.
std::string ConfigHash(const RolloutConfig& config, const RunSpec& spec,
                       const std::vector<std::string>& sim_overrides);

/// The configurations of `config`: samplers x action_horizons x drift_speeds, in that
/// nesting order. Throws ConfigError if a list is empty.
std::vector<RunSpec> ExpandRuns(const RolloutConfig& config);

/// One configuration of a sweep as it runs: its spec, label, the overrides every
/// simulator gets, and the configuration hash.
struct PlannedRun {
  RunSpec spec;                            ///< sampler, h, drift
  std::string label;                       ///< spec.Label()
  std::vector<std::string> sim_overrides;  ///< "key=value" settings of the simulators
  std::string config_hash;                 ///< ConfigHash of the run
};

/// Checks `config` as RunRollout does before starting anything (bounds, lists, task name,
/// drift target; with `spawn` the checkpoints and the weak policy a sampler needs) and
/// plans its configurations in sweep order. Throws ConfigError for a bad config and
/// RolloutError if a file to hash cannot be read.
std::vector<PlannedRun> PlanRuns(const RolloutConfig& config);

/// One JSON line per planned configuration, in sweep order, each `{"run": label,
/// "config": hash}`: the run label and configuration hash its episodes carry in
/// episodes.jsonl (and resume by). Runs nothing. Thread-safe.
std::string PlannedHashesJson(const std::vector<PlannedRun>& runs);

/// One-line JSON of an episode of configuration `run` (episodes.jsonl): run, config (the
/// configuration hash, when given), client, seed, steps, score (full precision), success,
/// held_steps, late_chunks, delay_steps_mean, delay_steps_max, diverged. Thread-safe.
std::string EpisodeJson(const EpisodeOutcome& episode, const std::string& run,
                        const std::string& config_hash = "");

/// The summary of one configuration.
struct RunSummary {
  std::string task;
  RunSpec spec;
  std::vector<EpisodeOutcome> episodes;  ///< ordered by seed
  MeanInterval score;                   ///< mean score and its 95% half-width
  RateInterval success;                 ///< success rate and its Wilson interval
  int held_steps = 0;                   ///< summed over episodes
  int late_chunks = 0;                  ///< summed over episodes
  /// The episodes' mean inference delay (EpisodeOutcome::delay_steps_mean), averaged over
  /// episodes, control steps.
  double delay_steps_mean = 0.0;
  int delay_steps_max = 0;              ///< the largest delay of any episode, control steps
  int diverged = 0;                     ///< episodes the physics ended early (failed)
  double wall_s = 0.0;                  ///< wall time of the configuration, s, summed over
                                        ///< the resumed invocations that ran its episodes
  std::string record_path;              ///< the HDF5 recording, if any
  /// The sampler as the chunks reported it (name, num_samples, beta), empty if none seen.
  std::string served_sampler;
  /// ConfigHash of the run (set by RunRollout), empty otherwise.
  std::string config_hash;
  /// One-line JSON: task, sampler, samples, beta, horizon, drift, episodes, score,
  /// success_rate, ci95 (score half-width), success_ci95, held_steps, late_chunks,
  /// delay_steps_mean, delay_steps_max, diverged (episodes), wall_s,
  /// record (the HDF5 recording's path) when there is one, run (the label) and config
  /// (the hash) when set. Strings are escaped.
  std::string Json() const;
};

/// Summarizes `episodes` of `spec` (sorts them by seed).
RunSummary Summarize(const std::string& task, const RunSpec& spec, std::vector<EpisodeOutcome> episodes);

/// A fixed-width table of summaries, one row per configuration, then one line per
/// configuration with episodes the physics ended early (RunSummary::diverged).
std::string FormatTable(const std::vector<RunSummary>& runs);

/// A paired comparison of two configurations on the same seeds.
struct PairedDifference {
  std::string label, baseline;  ///< RunSpec labels: `label` minus `baseline`
  int pairs = 0;                ///< seeds both ran
  MeanInterval score;           ///< mean per-seed score difference and its 95% half-width
};

/// For every configuration, its paired difference against the first configuration of the
/// same action horizon and drift with another sampler (the sweep's baseline sampler), over
/// the seeds both ran. Pairing removes the spread of initial states, so these intervals
/// are tighter than the table's.
std::vector<PairedDifference> PairedDifferences(const std::vector<RunSummary>& runs);

/// Lines "label - baseline: +d +- ci (paired over n seeds)".
std::string FormatPaired(const std::vector<PairedDifference>& diffs);

/// A failure of a rollout: a process that did not start or died, a timeout. The message
/// says which process or client, and points at its log.
class RolloutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Drives simulators in command mode over a Transport: sends each one RESET commands with
/// the seeds assigned to it, one episode at a time, re-sends unacknowledged commands,
/// and collects the END events. Not thread-safe; one per handling thread.
class EpisodeDriver {
 public:
  /// Subscribes on `transport` (which must outlive the driver).
  EpisodeDriver(Transport& transport, const Channels& channels);
  ~EpisodeDriver();
  EpisodeDriver(const EpisodeDriver&) = delete;
  EpisodeDriver& operator=(const EpisodeDriver&) = delete;

  /// Called while waiting, to fail early (e.g. when a started process died); throws.
  using Check = std::function<void()>;
  /// Called after every finished episode with (episodes done, total).
  using Progress = std::function<void(const EpisodeOutcome&, int done, int total)>;

  /// Waits until a policy heartbeat arrives and every instance in `configured` has
  /// published its config, both after this call began (pass an empty list to wait for
  /// the policy only). Throws RolloutError on timeout, naming what is missing.
  void WaitReady(const std::vector<std::string>& configured, std::chrono::milliseconds timeout,
                 const Check& check);
  /// Runs episodes `seeds` on `clients` (seed i goes to client i mod M, in order), each
  /// reset with `overrides`. Every END taken (and every re-sent END of one taken) is
  /// acknowledged on the episode-ack channel, so a simulator that re-sends END until
  /// acknowledged loses no episode to a lost message; a lost START is recovered by the
  /// re-sent RESET. Throws RolloutError when no episode ends for `episode_timeout` or a
  /// client never acknowledges its RESET.
  std::vector<EpisodeOutcome> Run(const std::vector<std::string>& clients,
                                 const std::vector<int64_t>& seeds,
                                 const std::vector<std::string>& overrides,
                                 std::chrono::milliseconds episode_timeout,
                                 std::chrono::milliseconds resend_period, const Check& check,
                                 const Progress& progress);
  /// Lockstep sweeps: an END that reports late chunks (a simulator's wait ran out its
  /// chunk timeout, so the episode would not reproduce) is acknowledged but not taken, and
  /// its seed runs again, up to `attempts` runs in all; then Run throws RolloutError.
  /// 0 (the default, for realtime clocks, where late chunks are measured): take it.
  void set_redo_late(int attempts) { redo_late_ = attempts; }
  /// Sends SHUTDOWN to `clients`.
  void Shutdown(const std::vector<std::string>& clients);
  /// "name n=N beta=B" of the last chunk each client received, by client.
  const std::map<std::string, std::string>& served_samplers() const { return served_; }
  /// Messages refused on the driver's subscriptions since it started: bytes that did not
  /// decode, inconsistent messages, and handler errors (logged with their channel).
  int64_t rejected_messages() const;

 private:
  struct Pending;
  void Send(Pending& p);

  Transport& transport_;
  Channels channels_;
  std::vector<SubscriptionId> subs_;
  int64_t command_seq_ = 0;
  int redo_late_ = 0;
  bool policy_seen_ = false;
  std::map<std::string, bool> configured_;
  std::map<std::string, std::string> served_;
  /// Acknowledges the END of (client, episode) to its simulator.
  void Acknowledge(const std::string& client, int64_t episode_id);

  std::vector<EpisodeEvent> events_;  // episode events received, not yet looked at
  int64_t ack_seq_ = 0;
  HandlerErrorCount handler_errors_;
};

/// Called after every episode of every configuration, for progress display.
using RolloutProgress = std::function<void(const RunSpec&, const EpisodeOutcome&, int done, int total)>;

/// Runs the whole sweep. Throws ConfigError for a bad config, RolloutError when a
/// process fails. Appends every episode to <out_dir>/episodes.jsonl as it completes and
/// rewrites <out_dir>/results.jsonl (one summary per configuration done) after every
/// configuration. With `resume` (the default) episodes already logged for the same run,
/// hash and seed are taken from the file instead of being run again; a configuration
/// with nothing left to run starts no process.
/// `stop` (optional, e.g. set by a signal handler) ends the sweep with a RolloutError;
/// the processes it started are stopped, and finished episodes stay in the files.
std::vector<RunSummary> RunRollout(const RolloutConfig& config, const RolloutProgress& progress = {},
                                   const std::atomic<bool>* stop = nullptr);

}  // namespace sgad
