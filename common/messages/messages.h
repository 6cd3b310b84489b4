#pragma once

// The messages the sgad processes exchange, as plain structs: no LCM here. The LCM types
// of lcmtypes/ are translated to and from these in one place (common/messages/translate.h),
// which checks what it decodes; every process works with these structs only.
//
// Array lengths of the LCM types (obs_dim, num_obs_keys, ...) are the sizes of the
// vectors here. All structs are plain data: copyable, thread-safe to read.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sgad {

/// The largest inference delay an observation may report (Observation::delay_steps),
/// control steps.
constexpr int kMaxDelaySteps = 1024;

/// One observation of one client at one control step (LCM: observation_t, channel
/// SGAD_OBS_<client_id>). Units are the task's (PushT: mm).
struct Observation {
  int64_t utime = 0;         ///< publication time, microseconds since the Unix epoch
  int64_t seq = 0;           ///< per-publisher sequence number
  std::string client_id;     ///< client that produced it, e.g. "sim0"
  std::string task;          ///< task name, e.g. "push_t"
  int64_t episode_id = 0;    ///< per-client episode counter, from 0
  int64_t episode_seed = 0;  ///< seed the episode was reset with; with the step it seeds the policy's noise
  int step = 0;              ///< control step within the episode, from 0
  int64_t sim_utime = 0;     ///< simulated time since episode start, microseconds
  std::vector<double> obs;   ///< observation vector
  /// The obs vectors of the steps before this one, oldest first (steps step-k .. step-1,
  /// fewer at the episode's start), each of obs.size() entries: the history the policy
  /// conditions on, carried so that a lost observation changes no decision.
  std::vector<std::vector<double>> history;
  /// Names of consecutive slices of `obs`, in order (robomimic obs keys, e.g.
  /// "agent_pos"); empty: unnamed. When named, the sizes add up to obs.size().
  std::vector<std::string> obs_keys;
  std::vector<int> obs_key_sizes;  ///< entries of `obs` in each named slice
  double reward = 0.0;       ///< reward of the last executed step, unitless
  bool success = false;      ///< task success reached at this step
  bool done = false;         ///< the episode ends with this observation
  bool wants_chunk = true;   ///< a chunk answering it will be executed
  int action_horizon = 0;    ///< h: actions the client executes of each chunk
  /// d: the client's measured inference delay in control steps (the max over its last
  /// chunks of the step the chunk was taken into execution minus its obs_step); 0 in
  /// lockstep and before the first chunk, at most kMaxDelaySteps.
  int delay_steps = 0;
  std::vector<double> action;  ///< the action executed to reach it (empty at step 0)
  bool held = false;         ///< that action was the hold action (no chunk in time)
  std::vector<double> state;           ///< flattened simulator state (robomimic "states")
  std::vector<double> drift_offset;    ///< displacement of the drift target (empty: no drift)
  std::vector<double> drift_velocity;  ///< drift target velocity per control step, same size

  /// The named slices as (name, size) pairs, in order.
  std::vector<std::pair<std::string, int>> Keys() const {
    std::vector<std::pair<std::string, int>> keys;
    for (size_t i = 0; i < obs_keys.size() && i < obs_key_sizes.size(); ++i) {
      keys.emplace_back(obs_keys[i], obs_key_sizes[i]);
    }
    return keys;
  }
};

/// The inference-time sampler that chose a chunk, and its settings (LCM:
/// sampler_settings_t). Settings a sampler does not use are 0.
struct SamplerSettings {
  std::string name;          ///< sampler name, e.g. "random"
  std::string scheduler;     ///< denoising scheduler, e.g. "ddpm"
  int inference_steps = 0;   ///< denoising steps per sample
  int num_samples = 0;       ///< candidates drawn per decision (N)
  double beta = 0.0;         ///< Self-GAD guidance scale per sample, unitless
  double ema_lambda = 0.0;   ///< temporal-ensembling weight of the prior, unitless
  double decay = 0.0;        ///< weight decay per overlap index, unitless
  int action_horizon = 0;    ///< h: actions executed per decision
};

/// A predicted action chunk for one client (LCM: action_chunk_t, channel
/// SGAD_ACT_<client_id>), answering one observation. Units are the task's.
struct ActionChunk {
  int64_t utime = 0;        ///< publication time, microseconds since the Unix epoch
  int64_t seq = 0;          ///< per-publisher sequence number
  std::string client_id;    ///< client the chunk is for
  int64_t episode_id = 0;   ///< episode of the observation it answers
  int64_t obs_seq = 0;      ///< seq of the observation it answers
  int obs_step = 0;         ///< control step of the observation it answers
  int horizon = 0;          ///< H: predicted steps, >= 1
  int action_dim = 0;       ///< A: length of one action, >= 1
  int start_index = 0;      ///< index of the first action to execute, in [0, H)
  std::vector<double> actions;  ///< H x A, step-major: action k is [k*A, (k+1)*A)
  SamplerSettings sampler;  ///< the sampler that chose it
  /// Weighted distance of each of the N candidates to the prior, task units (all 0 on an
  /// episode's first decision); its size is N, the candidates the sampler chose among.
  std::vector<double> candidate_distance;
  int chosen_index = -1;    ///< index of the chosen candidate in [0, N), -1 if none
  int64_t latency_us = 0;   ///< observation receipt to chunk ready, microseconds
  int64_t compute_us = 0;   ///< the service's compute time of the batch that decided it, microseconds
  int64_t queue_us = 0;     ///< observation receipt to the start of that batch, microseconds
  int batch_size = 0;       ///< decisions evaluated together in that batch (0: not reported)

  /// Entry d of action k (no bounds check beyond the vector's).
  double action(int k, int d) const { return actions[static_cast<size_t>(k * action_dim + d)]; }
  /// Actions from start_index on: H - start_index.
  int usable() const { return horizon - start_index; }
};

/// How an episode went, as its simulator reports it (LCM: the fields of episode_event_t).
/// Final in an END event; RESET and START carry the ids and the seed.
struct EpisodeOutcome {
  std::string client_id;   ///< simulator client that ran it
  std::string task;        ///< task name
  int64_t episode_id = 0;  ///< per-client episode counter, from 0
  int64_t seed = 0;        ///< seed the episode was reset with
  int steps = 0;           ///< control steps executed
  double score = 0.0;      ///< task score (PushT: max reward), unitless
  bool success = false;    ///< task success reached
  /// realtime: chunks that arrived after their first action was due; lockstep: waits that
  /// ran out chunk_timeout_s (the episode then does not reproduce)
  int late_chunks = 0;
  int held_steps = 0;      ///< steps that executed the hold action for lack of a chunk
  int chunks_accepted = 0; ///< chunks accepted (answers for this client and episode)
  int chunks_refused = 0;  ///< chunks refused (another client or episode, shape, values, too short)
  /// Mean inference delay of the chunks taken into execution (step taken - the step of
  /// the observation answered), control steps; 0 with none taken.
  double delay_steps_mean = 0.0;
  int delay_steps_max = 0;  ///< the largest such delay, control steps (<= kMaxDelaySteps)
  bool diverged = false;    ///< the physics diverged and ended the episode there, failed
};

/// The kind of an episode event.
enum class EpisodeEventKind {
  kReset,  ///< the simulator was reset; no step taken yet
  kStart,  ///< the first observation of the episode follows
  kEnd,    ///< the episode is over; the outcome is final
};

/// One episode lifecycle event (LCM: episode_event_t, channel SGAD_EPISODE).
struct EpisodeEvent {
  int64_t utime = 0;   ///< publication time, microseconds since the Unix epoch
  int64_t seq = 0;     ///< per-publisher sequence number
  EpisodeEventKind kind = EpisodeEventKind::kReset;  ///< what happened
  EpisodeOutcome outcome;  ///< the episode's ids and counters so far
};

/// An acknowledgement of an episode's END event (LCM: episode_ack_t, channel
/// SGAD_EPISODE_ACK). With missing steps it is a request: the simulator re-publishes those
/// observations and keeps re-sending END until a complete acknowledgement arrives.
struct EpisodeAck {
  int64_t utime = 0;        ///< publication time, microseconds since the Unix epoch
  int64_t seq = 0;          ///< per-publisher sequence number
  std::string sender;       ///< role of the acknowledging process, e.g. "rollout", "logger"
  std::string client_id;    ///< simulator client whose episode it acknowledges
  int64_t episode_id = 0;   ///< the episode acknowledged
  std::vector<int> missing_steps;  ///< steps whose observation the sender lacks (empty: complete)
};

/// The kind of a simulator command.
enum class SimCommandKind {
  kReset,     ///< end the current episode and reset with the seed and overrides
  kShutdown,  ///< end the current episode and exit
};

/// A command to simulator clients (LCM: sim_command_t, channel SGAD_SIM_CMD). A re-sent
/// command repeats seq and utime.
struct SimCommand {
  int64_t utime = 0;       ///< first publication time, microseconds since the Unix epoch
  int64_t seq = 0;         ///< per-publisher sequence number
  std::string client_id;   ///< target client, or "*" for every client
  SimCommandKind kind = SimCommandKind::kReset;  ///< what to do
  int64_t seed = 0;        ///< seed of the next episode (kReset)
  std::vector<std::string> overrides;  ///< config overrides "a.b=value" (kReset)
};

}  // namespace sgad
