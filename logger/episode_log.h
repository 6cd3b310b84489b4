#pragma once

// What the logger knows of one client's episode, and how it becomes a robomimic demo.
// No LCM here: the records are the plain message structs (common/messages/messages.h).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/messages/messages.h"
#include "common/robomimic/robomimic.h"

namespace sgad {

/// The records of one (client, episode). Not thread-safe.
class EpisodeLog {
 public:
  EpisodeLog(std::string client_id, int64_t episode_id, std::string task);

  /// Adds an observation; a retransmission (same seq as one already kept) is ignored.
  void AddObservation(Observation o);
  /// Adds a chunk; a re-sent chunk (same obs_seq) is kept once.
  void AddChunk(ActionChunk c);
  /// Sets the task name if it is not known yet (chunks do not carry it).
  void NameTask(const std::string& task) {
    if (task_.empty()) task_ = task;
  }
  /// Records the END event.
  void SetOutcome(const EpisodeOutcome& outcome);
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
  /// True once an observation with `done` arrived.
  bool has_done_observation() const { return done_step_ >= 0; }
  /// The episode's last step: END's step count, else the step of its done observation;
  /// -1 while neither arrived.
  int final_step() const;
  /// Steps in 0..final_step() whose observation has not arrived, ascending, at most `max`
  /// of them (empty while final_step() is unknown).
  std::vector<int> MissingSteps(size_t max) const;

  /// The robomimic demo: N = (observations - 1) samples pairing each observation with the
  /// next one; obs split by `keys` (name, size), or one key "obs" when they do not add up
  /// to the observation size. Extras: chunks/*, sim/* (step, held, delay_steps: the
  /// delay d each step's observation reported, control steps), drift/* when present.
  /// chunks/* holds every chunk's actions, timing, candidates and the h it reports.
  /// Typed attributes: client_id, task, sampler, chunk_shape (strings); episode_id, seed,
  /// late_chunks, held_steps, missing_observations, sampler_num_samples (int64); score,
  /// sampler_beta (float64); success, end_event (bool). Without the END event (end_event
  /// false) seed, success and held_steps come from the observations, score is the
  /// largest reward and late_chunks 0. missing_observations counts the steps up to the
  /// final one that never arrived.
  /// Throws std::runtime_error if fewer than two observations arrived.
  RobomimicEpisode ToRobomimic(const std::vector<std::pair<std::string, int>>& keys) const;
  /// The robomimic demo with obs split by the named keys the observations carry (one key
  /// "obs" when they are unnamed). Throws std::runtime_error as above, and
  /// std::invalid_argument if the keys change within the episode.
  RobomimicEpisode ToRobomimic() const;

  const std::string& client_id() const { return client_id_; }
  int64_t episode_id() const { return episode_id_; }
  const std::string& task() const { return task_; }

 private:
  std::string client_id_;
  int64_t episode_id_;
  std::string task_;
  std::map<int, Observation> observations_;  // by step
  std::map<int64_t, ActionChunk> chunks_;    // by obs_seq
  EpisodeOutcome outcome_;
  bool ended_ = false;
  int done_step_ = -1;  // step of the first done observation, -1: none
  std::string sim_config_;
};

}  // namespace sgad
