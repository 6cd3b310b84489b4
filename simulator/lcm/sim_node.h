#pragma once

// One simulator client on LCM: runs a task, publishes its observations on
// SGAD_OBS_<client>, executes the action chunks the policy answers on SGAD_ACT_<client>,
// and reports the episode lifecycle on SGAD_EPISODE. Two clocks:
//  - lockstep: every observation that needs a chunk waits for the chunk answering it
//    (deterministic, independent of latency);
//  - realtime: the task advances on the wall clock and executes the freshest chunk,
//    aligned by the step it answers; chunks that arrive after their first action was
//    due are counted late.
// Without a valid chunk in time the task's hold action is executed and counted, and the
// episode goes on when the policy returns.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/config/config.h"
#include "common/messages/messages.h"
#include "common/transport/channels.h"
#include "common/transport/handle_guard.h"
#include "common/transport/transport.h"
#include "simulator/lcm/sim_node_config.h"
#include "simulator/perturbation.h"
#include "simulator/task.h"

namespace sgad {

/// A simulator client. Not thread-safe except Stop(); run it on one thread.
class SimNode {
 public:
  /// Builds the task and subscribes on `transport` (which must outlive the node).
  /// `config_yaml` is the effective config, published on the config channel (with a
  /// task_config.horizon of 0 replaced by the task's resolved horizon).
  /// Throws std::invalid_argument / ConfigError for a bad task or config.
  SimNode(SimNodeConfig config, Transport& transport, std::string config_yaml);
  ~SimNode();
  SimNode(const SimNode&) = delete;
  SimNode& operator=(const SimNode&) = delete;

  /// Runs one episode from `seed` with the current config; returns how it ended (as its
  /// END event reports it).
  EpisodeOutcome RunEpisode(int64_t seed);
  /// Runs config.episodes episodes, or (episodes == 0) waits for RESET commands and runs
  /// an episode for each until SHUTDOWN or Stop(). Returns the outcomes.
  std::vector<EpisodeOutcome> Run();
  /// Asks the node to stop after the current step. Async-signal-safe.
  void Stop() { stop_.store(true); }

  /// Messages refused on the node's chunk and command subscriptions since it started:
  /// bytes that did not decode, inconsistent messages, and handler errors (logged with
  /// their channel). Chunks that decode but do not fit the episode count as bad chunks.
  int64_t rejected_messages() const;
  /// Observations re-published for a logger that lacked them, since start.
  int64_t filled_observations() const { return filled_; }
  /// END events whose acknowledgements did not all arrive within end_ack_timeout_s.
  int64_t unacknowledged_ends() const { return unacked_ends_; }
  /// The task (read-only view).
  const Task& task() const { return *task_; }
  /// The inference delay d the next observation reports, control steps (see
  /// SimNodeConfig::delay_window).
  int delay_steps() const;

 private:
  struct Chunk {
    int64_t obs_seq = 0;
    int obs_step = 0;
    int start_index = 0;
    int64_t arrival_utime = 0;
    bool taken = false;       // taken into execution (its delay recorded); the realtime and
                              // plain lockstep clocks read it
    Eigen::MatrixXd actions;  // A x H
  };

  /// Records the delay of a chunk answering step `obs_step` taken into execution at
  /// control step `step`.
  void RecordDelay(int step, int obs_step);

  /// Keeps `m` as the freshest chunk if it is valid for the current episode; counts and
  /// logs a refusal otherwise. `arrival_utime` is when it was received.
  void AcceptChunk(const ActionChunk& m, int64_t arrival_utime);
  /// Counts a refused chunk and logs `reason` (once per episode and reason).
  void RefuseChunk(const std::string& reason);
  void PublishObservation(int step, const StepResult& last, const Eigen::VectorXd* action,
                          bool held, bool wants_chunk);
  /// Publishes the last observation again, unchanged but for its utime (a lost message
  /// or a restarted policy then still gets answered).
  void ResendObservation();
  /// Publishes a new event and returns it (as sent, for re-sending).
  EpisodeEvent PublishEvent(EpisodeEventKind kind, const EpisodeOutcome& o);
  /// Publishes `e` again, unchanged but for its utime (receivers take it once by client,
  /// episode and seq).
  void RepublishEvent(EpisodeEvent& e);
  /// With end_ack_from: re-sends END until every process named there acknowledged it
  /// (or end_ack_timeout_s passed, logged and counted), re-publishing the observations a
  /// logger asks for meanwhile.
  void AwaitEndAcks(EpisodeEvent& end);
  /// Re-publishes the observations asked for by a logger on the fill channel.
  void ServeFills();
  void PublishConfig();
  /// Applies a RESET command's overrides; returns false (logged) if they are invalid.
  bool Reconfigure(const std::vector<std::string>& overrides);
  /// True when the current episode must end early (Stop(), or a command in command mode).
  bool Interrupted() const;
  /// Lockstep: handles messages until the chunk answering the last observation that
  /// wanted one arrives (true), its answer is refused, chunk_timeout_s passes, or the
  /// episode is interrupted (false), re-sending the observation every resend_period_s.
  /// A wait that runs out chunk_timeout_s counts as a late chunk (the episode would not
  /// reproduce).
  bool AwaitAnswer();
  void RunLockstep(EpisodeOutcome* o);
  /// Steps the task with `chunk`'s action for the current step t (its index start_index
  /// + t - obs_step, perturbed by the action noise) or, with no chunk or no action for t,
  /// the hold action (counted in o->held_steps); records success in `o`. Writes the
  /// action executed and whether it was held.
  StepResult StepAligned(const Chunk* chunk, EpisodeOutcome* o, Eigen::VectorXd* action, bool* held);
  /// Lockstep with lockstep_delay_steps > 0 (see SimNodeConfig).
  void RunLockstepDelayed(EpisodeOutcome* o);
  void RunRealtime(EpisodeOutcome* o);
  Eigen::VectorXd Perturb(const Eigen::VectorXd& action);

  SimNodeConfig config_;
  std::string config_yaml_;
  Transport& transport_;
  std::unique_ptr<Task> task_;
  std::unique_ptr<ActionNoise> noise_;
  std::mt19937_64 noise_rng_;
  SubscriptionId chunk_sub_ = 0, command_sub_ = 0, ack_sub_ = 0;
  std::deque<std::vector<double>> obs_window_;  // obs of the last obs_history steps, oldest first
  std::vector<Observation> episode_obs_;  // every observation of the current (or last) episode, by step
  std::set<std::string> acked_;           // who acknowledged the current episode's END
  std::set<int> fill_requests_;           // steps a logger asked for, not yet re-published
  std::optional<EpisodeEvent> start_event_;  // the current episode's START, as sent
  int64_t episode_command_seq_ = -1, episode_command_utime_ = 0;  // the command that started it
  int64_t filled_ = 0, unacked_ends_ = 0;
  std::optional<Chunk> latest_;          // newest valid chunk of the current episode
  std::optional<Observation> last_obs_;  // the last observation published
  int64_t episode_id_ = -1;
  int64_t episode_seed_ = 0;
  int64_t obs_seq_ = 0, event_seq_ = 0, config_seq_ = 0;
  int64_t last_obs_seq_ = -1;            // seq of the last observation that wanted a chunk
  int64_t refused_answer_seq_ = -1;      // lockstep: seq of an observation whose answer was refused
  std::set<std::string> refusals_logged_;  // reasons logged in this episode
  int bad_chunks_ = 0;
  int chunks_ = 0;
  int late_chunks_ = 0;
  std::deque<int> delays_;  // delays of the last delay_window chunks taken, steps, oldest first
  int64_t episode_delay_sum_ = 0;  // this episode's chunks taken: summed delay, steps
  int episode_delay_count_ = 0, episode_delay_max_ = 0;  // their number, the largest delay
  Eigen::Vector2d drift_origin_ = Eigen::Vector2d::Zero();
  std::deque<SimCommand> commands_;
  int64_t last_command_seq_ = -1, last_command_utime_ = 0;  // the last command taken
  HandlerErrorCount handler_errors_;
  std::atomic<bool> stop_{false};
};

}  // namespace sgad
