#pragma once

// What sgad-top knows about the processes it hears: one entry per policy service (from
// its status heartbeats) and one per simulator client (from its observations, the chunks
// answering them, its episode events and its config announcements). The model has no
// LCM in it: it is fed plain messages with their receive times and turns them into the
// rows of a snapshot. Tables are bounded; whatever does not fit is counted, not kept.

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/messages/messages.h"

namespace sgad {

/// One policy heartbeat (the fields of policy_status_t). Units as named. Plain data.
struct PolicyStatus {
  int64_t utime = 0;           ///< publication time, microseconds since the Unix epoch
  int64_t seq = 0;             ///< per-publisher sequence number
  std::string service_id;      ///< the service's name
  int64_t uptime_us = 0;       ///< time since the service started, microseconds
  std::vector<std::string> clients;  ///< ids of the clients it has seen
  int64_t chunks_served = 0;   ///< chunks published since start
  int64_t latency_p50_us = 0;  ///< median inference latency over the last window, microseconds
  int64_t latency_p99_us = 0;  ///< 99th percentile inference latency, microseconds
  int queue_depth = 0;         ///< observations waiting at publication time
  int64_t batches = 0;         ///< batched evaluations since start
  int64_t window_batches = 0;  ///< batched evaluations since the previous heartbeat
  int batch_p50 = 0;           ///< median decisions per batch in that window (0: none)
  int batch_p90 = 0;           ///< 90th percentile of decisions per batch in that window
  int batch_max = 0;           ///< largest batch in that window
  int64_t malformed = 0;       ///< undecodable or inconsistent observations
  int64_t stale = 0;           ///< observations older than the service's maximum age
  int64_t out_of_order = 0;    ///< observations whose seq did not increase
  int64_t unknown_client = 0;  ///< observations from clients it does not serve
  int64_t errors = 0;          ///< internal errors while serving
  bool authenticated = false;  ///< the service has a deployment key
  int64_t auth_missing = 0;    ///< observations dropped without an authentication trailer
  int64_t auth_bad_mac = 0;    ///< dropped: the MAC did not verify
  int64_t auth_replayed = 0;   ///< dropped: a replay
  int64_t auth_too_old = 0;    ///< dropped: behind the replay window
  int64_t auth_clock_skew = 0; ///< dropped: sent too far from the service's clock
};

/// Limits and timeouts of a TopModel. Plain data.
struct TopLimits {
  double stale_after_s = 3.0;  ///< silent this long: marked stale, s
  double drop_after_s = 30.0;  ///< silent this long: dropped, s
  int max_policies = 32;       ///< policies tracked at once
  int max_simulators = 256;    ///< simulators tracked at once
  int max_processes = 512;     ///< process configs remembered at once
};

/// A named counter, e.g. ("stale", 3). Plain data.
using NamedCount = std::pair<std::string, int64_t>;

/// One policy row of a snapshot. Plain data.
struct PolicyRow {
  std::string id;             ///< service id (as received; not sanitized)
  bool stale = false;         ///< no heartbeat for longer than stale_after_s
  double age_s = 0;           ///< time since its last heartbeat, s
  double uptime_s = 0;        ///< the service's uptime at that heartbeat, s
  int64_t client_count = 0;   ///< clients it has seen
  std::vector<std::string> clients;  ///< their ids (at most the first 64)
  int64_t chunks_served = 0;  ///< chunks published since start
  double chunk_rate = -1;     ///< chunks per second between its last two heartbeats (-1: unknown)
  double batch_rate = -1;     ///< batches per second between its last two heartbeats (-1: unknown)
  double latency_p50_ms = 0;  ///< median inference latency, ms
  double latency_p99_ms = 0;  ///< 99th percentile inference latency, ms
  int queue_depth = 0;        ///< observations waiting
  int64_t batches = 0;        ///< batches since start
  int batch_p50 = 0;          ///< batch-size median of the last window
  int batch_p90 = 0;          ///< batch-size 90th percentile of the last window
  int batch_max = 0;          ///< largest batch of the last window
  /// Rejections and errors by reason, every reason listed (malformed, stale, out_of_order,
  /// unknown_client, errors).
  std::vector<NamedCount> rejections;
  bool authenticated = false;  ///< the service has a deployment key
  /// Observations dropped by authentication, by reason (missing, bad_mac, replayed,
  /// too_old, clock_skew).
  std::vector<NamedCount> auth_rejections;
  int64_t heartbeats = 0;         ///< heartbeats heard
  int64_t missed_heartbeats = 0;  ///< heartbeats lost (gaps in seq)
  std::string sampler;            ///< sampler name from its config announcement ("" unknown)
};

/// One simulator row of a snapshot. Counters are of the current (or last) episode.
/// Plain data.
struct SimRow {
  std::string id;           ///< client id (as received; not sanitized)
  std::string state;        ///< "run", "end" (its last episode ended) or "stale"
  bool stale = false;       ///< nothing heard for longer than stale_after_s
  double age_s = 0;         ///< time since the last message from or for it, s
  std::string task;         ///< task name
  std::string clock;        ///< "lockstep" or "realtime" from its config ("" unknown)
  std::string sampler;      ///< the sampler of the newest chunk it was sent ("" none yet)
  int64_t episode = -1;     ///< episode id (-1: none yet)
  int64_t seed = 0;         ///< seed of the episode
  int step = 0;             ///< newest control step heard
  int action_horizon = 0;   ///< h its observations carry
  int held = 0;             ///< steps held for lack of a chunk
  int late = 0;             ///< chunks that arrived after the step they answer had passed
  int chunks = 0;           ///< chunks answering this episode's observations
  /// The inference delay d the client reported with its newest observation
  /// (observation_t.delay_steps), control steps (-1: no chunk of the episode seen yet).
  int delay = -1;
  int delay_max = -1;       ///< the largest delay of the episode (-1: none yet)
  double rtt_ms = -1;       ///< newest observation-to-chunk time as heard here, ms (-1: unknown)
  bool ended = false;       ///< the episode's END event was heard (counters are final)
  double score = -1;        ///< the score of the last ended episode (-1: none yet)
  bool success = false;     ///< the last ended episode succeeded
  int64_t episodes_ended = 0;  ///< END events heard
};

/// Another process that announced its config (a logger, a rollout runner, ...).
struct ProcessRow {
  std::string process;   ///< executable name, e.g. "sgad-logger"
  std::string instance;  ///< its instance id
  double age_s = 0;      ///< time since its last announcement, s
};

/// Everything sgad-top shows at one moment. Plain data.
struct TopSnapshot {
  int64_t utime = 0;                ///< when it was taken, microseconds since the Unix epoch
  std::vector<PolicyRow> policies;  ///< by id
  std::vector<SimRow> simulators;   ///< by id
  std::vector<ProcessRow> others;   ///< processes that are neither, by name and instance
  int max_policies = 0;             ///< the policy table's cap
  int max_simulators = 0;           ///< the simulator table's cap
  int64_t untracked_policy_messages = 0;  ///< heartbeats of policies beyond the cap
  int64_t untracked_sim_messages = 0;     ///< messages of simulators beyond the cap
  int64_t ignored_messages = 0;     ///< messages that did not fit (a channel naming another
                                    ///< client, an older episode, an unknown simulator)
  // The monitor's own reception (filled by TopMonitor; 0 in a bare model).
  std::string url;                  ///< the LCM URL listened on
  bool authenticated = false;       ///< the monitor verifies a deployment key
  int64_t received = 0;             ///< messages received
  int64_t decode_errors = 0;        ///< messages that did not decode or were inconsistent
  int64_t handler_errors = 0;       ///< handler failures survived
  int64_t auth_dropped = 0;         ///< messages dropped by authentication
};

/// The tables of sgad-top. Not thread-safe: feed it and read it from one thread. Every
/// input is survivable: ids are kept as received (the view sanitizes them), sizes are
/// bounded, and nothing throws for bad input.
class TopModel {
 public:
  /// Throws std::invalid_argument for limits that are not positive.
  explicit TopModel(const TopLimits& limits);

  /// A policy heartbeat received at `recv_utime` (microseconds since the Unix epoch).
  void OnStatus(const PolicyStatus& status, int64_t recv_utime);
  /// An observation received on the channel of client `channel_client`.
  void OnObservation(const Observation& obs, const std::string& channel_client, int64_t recv_utime);
  /// A chunk received on the channel of client `channel_client`.
  void OnChunk(const ActionChunk& chunk, const std::string& channel_client, int64_t recv_utime);
  /// An episode event.
  void OnEpisode(const EpisodeEvent& event, int64_t recv_utime);
  /// A process config announcement; `yaml` is read for the few values shown (a sim's
  /// clock and task, a policy's sampler); YAML that does not parse is ignored.
  void OnProcessConfig(const std::string& process, const std::string& instance,
                       const std::string& yaml, int64_t recv_utime);

  /// Drops the entries silent for longer than drop_after_s at `now_utime`.
  void Expire(int64_t now_utime);
  /// The rows at `now_utime` (call Expire first to leave out dropped ones).
  TopSnapshot Snapshot(int64_t now_utime) const;

  /// Policies tracked now.
  size_t policy_count() const { return policies_.size(); }
  /// Simulators tracked now.
  size_t simulator_count() const { return sims_.size(); }

 private:
  struct Policy {
    PolicyStatus last;
    bool has_previous = false;
    PolicyStatus previous;
    int64_t client_count = 0;
    int64_t last_heard = 0;
    int64_t heartbeats = 0;
    int64_t missed = 0;
  };
  struct Sim {
    std::string task;
    std::string sampler;
    int64_t episode = -1;
    int64_t seed = 0;
    int step = 0;
    int action_horizon = 0;
    int held = 0, late = 0, chunks = 0;
    int delay = -1, delay_max = -1;
    double rtt_ms = -1;
    bool ended = false;
    double score = -1;
    bool success = false;
    int64_t episodes_ended = 0;
    int64_t last_obs_seq = -1;    // newest observation seq of the episode
    int64_t last_chunk_obs_seq = -1;  // obs_seq of the newest chunk of the episode
    int64_t last_event_seq = -1;
    int64_t last_heard = 0;
    std::deque<std::pair<int64_t, int64_t>> recent_obs;  // (seq, recv utime), newest last
  };
  struct Process {
    int64_t last_heard = 0;
    size_t yaml_size = 0;
    size_t yaml_hash = 0;
    std::string clock;    // sgad-sim
    std::string task;     // sgad-sim
    std::string sampler;  // sgad-policy
  };

  /// The entry of simulator `id`, created if there is room; null (counted) if not.
  Sim* FindOrAddSim(const std::string& id);
  /// Starts episode `episode` of `sim` (counters back to zero).
  static void StartEpisode(Sim* sim, int64_t episode);

  TopLimits limits_;
  std::map<std::string, Policy> policies_;
  std::map<std::string, Sim> sims_;
  std::map<std::pair<std::string, std::string>, Process> processes_;
  int64_t untracked_policy_messages_ = 0;
  int64_t untracked_sim_messages_ = 0;
  int64_t ignored_messages_ = 0;
};

}  // namespace sgad
