#pragma once

// What the logger knows of one client's episode, and how it becomes a robomimic demo.
// No LCM here: the logger node copies messages into these records.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/robomimic/robomimic.h"

namespace sgad {

/// One observation of an episode (from observation_t).
struct ObservationRecord {
  int step = 0;                 ///< control step
  int64_t seq = 0;              ///< publisher sequence number
  int64_t utime = 0;            ///< publication time, microseconds since the Unix epoch
  std::vector<double> obs;      ///< observation vector, task units
  std::vector<double> action;   ///< action executed to reach it (empty at step 0), task units
  bool held = false;            ///< that action was the hold action
  double reward = 0.0;          ///< reward after that action
  bool success = false;         ///< task success after that action
  bool done = false;            ///< last observation of the episode
  std::vector<double> state;    ///< flattened simulator state
  std::vector<double> drift_offset;    ///< drift target displacement, task units
  std::vector<double> drift_velocity;  ///< drift target velocity, task units per step
};

/// One action chunk received for the episode (from action_chunk_t).
struct ChunkRecord {
  int64_t utime = 0;          ///< publication time, microseconds since the Unix epoch
  int64_t obs_seq = 0;        ///< observation it answers
  int obs_step = 0;           ///< step of that observation
  int start_index = 0;        ///< first index to execute
  int horizon = 0;            ///< H
  int action_dim = 0;         ///< A
  std::vector<double> actions;  ///< H x A, row-major (step-major), task units
  int64_t latency_us = 0;     ///< inference latency, microseconds
  int chosen_index = -1;      ///< chosen candidate, -1 without a prior
  int num_candidates = 0;     ///< candidates with a distance to the prior
  std::string sampler;        ///< sampler name
  double beta = 0.0;          ///< Self-GAD beta (0 for other samplers)
  int num_samples = 0;        ///< N
};

/// How the episode ended (from the END episode_event_t).
struct EpisodeOutcomeRecord {
  int64_t seed = 0;
  int num_steps = 0;
  double score = 0.0;
  bool success = false;
  int late_chunks = 0;
  int held_steps = 0;
};

/// The records of one (client, episode). Not thread-safe.
class EpisodeLog {
 public:
  EpisodeLog(std::string client_id, int64_t episode_id, std::string task);

  /// Adds an observation; a retransmission (same seq as one already kept) is ignored.
  void AddObservation(ObservationRecord o);
  /// Adds a chunk; a re-sent chunk (same obs_seq) is kept once.
  void AddChunk(ChunkRecord c);
  /// Sets the task name if it is not known yet (chunks do not carry it).
  void NameTask(const std::string& task) {
    if (task_.empty()) task_ = task;
  }
  /// Records the END event.
  void SetOutcome(const EpisodeOutcomeRecord& outcome);
  /// Sets the YAML config the client's simulator published last before this episode
  /// (its effective task config); empty: not heard.
  void SetSimConfig(std::string yaml) { sim_config_ = std::move(yaml); }

  /// robomimic env_args JSON true to this episode's run: from the simulator's config
  /// (horizon, drift target and velocity, action noise) when it was heard and parses,
  /// else from what the observations carried (the drift velocity).
  std::string EnvArgs() const;

  /// True once the END event arrived.
  bool ended() const { return ended_; }
  /// True once the observation of the final step (or a done one) arrived.
  bool has_final_observation() const;
  /// Observations kept.
  int num_observations() const { return static_cast<int>(observations_.size()); }

  /// The robomimic demo: N = (observations - 1) samples pairing each observation with the
  /// next one; obs split by `keys` (name, size), or one key "obs" when they do not add up
  /// to the observation size. Extras: chunks/*, sim/* (step, held), drift/* when present.
  /// Typed attributes: client_id, task, sampler, chunk_shape (strings); episode_id, seed,
  /// late_chunks, held_steps, missing_observations, sampler_num_samples (int64); score,
  /// sampler_beta (float64); success (bool).
  /// Throws std::runtime_error if fewer than two observations arrived.
  RobomimicEpisode ToRobomimic(const std::vector<std::pair<std::string, int>>& keys) const;

  const std::string& client_id() const { return client_id_; }
  int64_t episode_id() const { return episode_id_; }
  const std::string& task() const { return task_; }

 private:
  std::string client_id_;
  int64_t episode_id_;
  std::string task_;
  std::map<int, ObservationRecord> observations_;  // by step
  std::map<int64_t, ChunkRecord> chunks_;          // by obs_seq
  EpisodeOutcomeRecord outcome_;
  bool ended_ = false;
  std::string sim_config_;
};

}  // namespace sgad
