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
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/config/config.h"
#include "common/transport/channels.h"
#include "common/transport/transport.h"
#include "simulator/perturbation.h"
#include "simulator/task.h"

namespace sgad {

class observation_t;  // the LCM message (sgad/observation_t.hpp)

/// The configuration of one sgad-sim process.
struct SimNodeConfig {
  LcmConfig lcm;                    ///< the LCM connection
  Channels channels;                ///< channel names
  std::string client_id = "sim0";   ///< this client's id (channel suffix)
  std::string task = "push_t";      ///< registry name of the task
  TaskConfig task_config;           ///< drift and horizon of the task
  ActionNoiseConfig action_noise;   ///< inference-time action noise
  std::string clock = "lockstep";   ///< "lockstep" or "realtime"
  int action_horizon = 8;           ///< h: actions executed per chunk
  double chunk_timeout_s = 5.0;     ///< lockstep: hold after waiting this long for a chunk, s
  double resend_period_s = 0.25;    ///< lockstep: re-send an unanswered observation this often, s
  double realtime_factor = 1.0;     ///< realtime: simulated seconds per wall second
  int64_t seed = 0;                 ///< seed of the first episode; episode i uses seed + i
  int episodes = 1;                 ///< episodes to run, then exit; 0: run episodes on commands

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("lcm", lcm);
    a.Field("channels", channels);
    a.Field("client_id", client_id);
    a.Field("task", task);
    a.Field("task_config", task_config);
    a.Field("action_noise", action_noise);
    a.Field("clock", clock, OneOf({"lockstep", "realtime"}));
    a.Field("action_horizon", action_horizon, InRange(1, 1024));
    a.Field("chunk_timeout_s", chunk_timeout_s, AtLeast(0.001));
    a.Field("resend_period_s", resend_period_s, AtLeast(0.001));
    a.Field("realtime_factor", realtime_factor, AtLeast(0.01));
    a.Field("seed", seed);
    a.Field("episodes", episodes, AtLeast(0));
  }
};

/// How an episode ended.
struct EpisodeOutcome {
  int64_t episode_id = 0;
  int64_t seed = 0;
  int steps = 0;           ///< control steps executed
  double score = 0.0;      ///< task score (PushT: max reward)
  bool success = false;    ///< task success reached
  int late_chunks = 0;     ///< realtime: chunks that arrived after their first action was due
  int held_steps = 0;      ///< steps that executed the hold action
  int bad_chunks = 0;      ///< chunks refused (wrong client, episode, shape or values)
  int chunks = 0;          ///< chunks accepted (answers for this client and episode)
};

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

  /// Runs one episode from `seed` with the current config; returns how it ended.
  EpisodeOutcome RunEpisode(int64_t seed);
  /// Runs config.episodes episodes, or (episodes == 0) waits for RESET commands and runs
  /// an episode for each until SHUTDOWN or Stop(). Returns the outcomes.
  std::vector<EpisodeOutcome> Run();
  /// Asks the node to stop after the current step. Async-signal-safe.
  void Stop() { stop_.store(true); }

  /// The task (read-only view).
  const Task& task() const { return *task_; }

 private:
  struct Chunk {
    int64_t obs_seq = 0;
    int obs_step = 0;
    int start_index = 0;
    int64_t arrival_utime = 0;
    Eigen::MatrixXd actions;  // A x H
  };

  /// Keeps `chunk` as the freshest if it is valid for the current episode.
  void AcceptChunk(Chunk chunk, const std::string& client_id, int64_t episode_id);
  void PublishObservation(int step, const StepResult& last, const Eigen::VectorXd* action,
                          bool held, bool wants_chunk);
  /// Publishes the last observation again, unchanged but for its utime (a lost message
  /// or a restarted policy then still gets answered).
  void ResendObservation();
  void PublishEvent(int8_t event, const EpisodeOutcome& o);
  void PublishConfig();
  /// Applies a RESET command's overrides; returns false (logged) if they are invalid.
  bool Reconfigure(const std::vector<std::string>& overrides);
  /// True when the current episode must end early (Stop(), or a command in command mode).
  bool Interrupted() const;
  void RunLockstep(EpisodeOutcome* o);
  void RunRealtime(EpisodeOutcome* o);
  Eigen::VectorXd Perturb(const Eigen::VectorXd& action);

  SimNodeConfig config_;
  std::string config_yaml_;
  Transport& transport_;
  std::unique_ptr<Task> task_;
  std::unique_ptr<ActionNoise> noise_;
  std::mt19937_64 noise_rng_;
  SubscriptionId chunk_sub_ = 0, command_sub_ = 0;
  std::optional<Chunk> latest_;          // newest valid chunk of the current episode
  std::unique_ptr<observation_t> last_obs_;  // the last observation published
  int64_t episode_id_ = -1;
  int64_t episode_seed_ = 0;
  int64_t obs_seq_ = 0, event_seq_ = 0, config_seq_ = 0;
  int64_t last_obs_seq_ = -1;            // seq of the last observation that wanted a chunk
  int bad_chunks_ = 0;
  int chunks_ = 0;
  int late_chunks_ = 0;
  Eigen::Vector2d drift_origin_ = Eigen::Vector2d::Zero();
  struct Command {
    int8_t command;
    int64_t seed;
    std::vector<std::string> overrides;
  };
  std::deque<Command> commands_;
  int64_t last_command_seq_ = -1, last_command_utime_ = 0;  // the last command taken
  std::atomic<bool> stop_{false};
};

}  // namespace sgad
