#pragma once

// sgad-logger's node: subscribes to every sgad channel and records the session into a
// robomimic-style HDF5 file (one data/demo_<i> per finished episode of each client,
// mask/train and mask/valid over them, env_args from the simulator's published config,
// the service status over time, and the effective config of every process), optionally
// beside an LCM event log that lcm-logplayer can replay.

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.h"
#include "common/robomimic/robomimic.h"
#include "common/transport/channels.h"
#include "common/transport/event_log.h"
#include "common/transport/transport.h"
#include "logger/episode_log.h"
#include "logger/logger_config.h"

namespace sgad {

/// Records a session. Not thread-safe except Stop(); run it on one thread. Handlers never
/// throw into LCM; a message that cannot be recorded is counted and logged.
class LoggerNode {
 public:
  /// Subscribes on `transport` (which must outlive the node); `config_yaml` is the
  /// logger's own effective config, stored with the others. Throws on a bad output path.
  LoggerNode(const LoggerConfig& config, Transport& transport, std::string config_yaml);
  ~LoggerNode();
  LoggerNode(const LoggerNode&) = delete;
  LoggerNode& operator=(const LoggerNode&) = delete;

  /// Handles messages for up to `timeout`, then writes every episode that is finished.
  void SpinOnce(std::chrono::milliseconds timeout);
  /// Spins until Stop(); then takes the messages still waiting (until 200 ms pass without
  /// one, at most 5 s), and writes what is finished and the status table.
  void Run();
  /// Asks Run() to return. Async-signal-safe.
  void Stop() { stop_.store(true); }

  /// Episodes written so far.
  int episodes_written() const { return static_cast<int>(written_.size()); }
  /// Messages that could not be recorded (e.g. an episode too short to form a demo).
  int64_t errors() const { return errors_; }
  /// Requests for missing observations sent (one per episode and request period).
  int64_t fill_requests() const { return fill_requests_; }
  /// Episodes written with observations missing (after fill_timeout_s).
  int64_t episodes_with_gaps() const { return gappy_; }
  /// Episodes in progress (messages seen, not yet written or dropped).
  int open_episodes() const { return static_cast<int>(open_.size()); }
  /// Messages refused on the logger's subscriptions since start: bytes that did not
  /// decode and inconsistent messages (counted per subscription by the transport).
  int64_t rejected_messages() const;

 private:
  using EpisodeKey = std::pair<std::string, int64_t>;  // (client, episode)

  /// The open episode (client, episode), created if new; null (counted, logged once) when
  /// max_open_episodes are open already. Marks it active now.
  EpisodeLog* Episode(const std::string& client, int64_t episode, const std::string& task);
  /// Drops the open episodes that saw no message for open_episode_timeout_s and have not
  /// ended (counted and logged).
  void ExpireOpen();
  /// Writes every ended episode whose final observation arrived (or whose grace period
  /// passed, or all ended ones when shutting down).
  void WriteFinished(bool shutting_down);
  void WriteStatus();
  /// Publishes an acknowledgement of episode `key` (complete when `missing` is empty).
  void PublishAck(const EpisodeKey& key, const std::vector<int>& missing);
  /// Remembers that `key` was written (bounded), so its late messages are ignored and a
  /// re-sent END is acknowledged again.
  void MarkWritten(const EpisodeKey& key);
  /// The output, created on the first episode with that episode's env_args.
  RobomimicWriter& Writer(const std::string& env_args);
  /// Rewrites mask/train and mask/valid over every demo written so far.
  void WriteMasks();

  LoggerConfig config_;
  Transport& transport_;
  std::unique_ptr<RobomimicWriter> writer_;
  std::string env_args_;  // data/env_args of writer_
  std::unique_ptr<EventLogWriter> event_log_;
  std::map<EpisodeKey, std::unique_ptr<EpisodeLog>> open_;
  std::map<EpisodeKey, int64_t> ended_at_;  // utime the END event arrived
  std::map<EpisodeKey, int64_t> active_at_;  // utime of the last message of each open episode
  std::map<EpisodeKey, int64_t> done_at_;    // utime the done observation arrived
  std::map<EpisodeKey, int64_t> requested_at_;  // utime of the last request for missing observations
  std::set<EpisodeKey> written_keys_;        // episodes written, bounded (oldest dropped)
  std::deque<EpisodeKey> written_order_;     // written_keys_ in the order written
  int64_t ack_seq_ = 0, fill_requests_ = 0, gappy_ = 0;
  int64_t next_announce_utime_ = 0;
  bool refused_logged_ = false;
  std::vector<std::string> written_;
  std::map<std::string, std::string> configs_;     // "process:instance" -> YAML
  std::map<std::string, std::string> sim_configs_;  // client -> YAML of its sgad-sim
  std::vector<std::vector<double>> status_rows_;
  size_t status_rows_written_ = 0;
  std::vector<SubscriptionId> subscriptions_;
  int64_t errors_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace sgad
