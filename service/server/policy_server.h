#pragma once

// The policy service's core, without LCM: per-client observation histories and priors,
// validation of incoming observations, batching of pending decisions, and the service's
// counters. The LCM node (service/lcm/) only translates messages to these calls and back.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/config/config.h"
#include "common/messages/messages.h"
#include "model/policy.h"
#include "service/samplers/sampler.h"
#include "service/server/server_config.h"

namespace sgad {

class WorkerPool;

/// One observation as the core sees it: the message struct itself. When both its
/// obs_keys and the policy's are given, the policy's keys are taken out of `obs` by name,
/// in the policy's order, so a task that observes more (e.g. a drifting goal) still fits.
using ObservationInput = Observation;

/// Why an observation was refused.
enum class Rejection {
  kNone,           ///< accepted
  kMalformed,      ///< wrong dimension or non-finite values
  kOutOfOrder,     ///< seq did not increase (or the step went back within an episode)
  kStale,          ///< older than max_obs_age_s
  kUnknownClient,  ///< not in ServerConfig::clients
  kDuplicate,      ///< a retransmission of the client's last observation (not an error)
  kBadActionHorizon,  ///< action_horizon outside 1..H-To+1 (counted as malformed too)
  kOverCapacity,      ///< a new client while max_clients have state (counted as unknown too)
};

/// A short name of a rejection, e.g. "stale".
const char* RejectionName(Rejection r);

/// A chunk ready to publish.
struct ChunkOutput {
  std::string client_id;
  int64_t episode_id = 0;
  int64_t obs_seq = 0;     ///< seq of the observation it answers
  int obs_step = 0;        ///< step of the observation it answers
  int start_index = 0;     ///< index of the first action to execute (To-1)
  int action_horizon = 0;  ///< h the client executes of it (from the observation)
  SamplerResult result;    ///< the chunk (A x H, task units) and its diagnostics
  int64_t latency_us = 0;  ///< from the observation's arrival to the chunk, microseconds
  int64_t queue_us = 0;    ///< from the observation's arrival to its batch's start, microseconds
  int64_t compute_us = 0;  ///< the service's compute time of its batch, microseconds
  int batch_size = 0;      ///< decisions evaluated in its batch, this one included
};

/// The distribution of decisions per batch over a window of batches. Plain data.
struct BatchSizeStats {
  int64_t batches = 0;  ///< batches in the window
  int p50 = 0;          ///< median decisions per batch (0 without batches)
  int p90 = 0;          ///< 90th percentile of decisions per batch
  int max = 0;          ///< the largest batch
  double mean = 0.0;    ///< mean decisions per batch
};

/// Counters and latency figures of a server.
struct ServerStats {
  std::vector<std::string> clients;  ///< clients seen, sorted
  /// The delay d (control steps) each of `clients` reported with its last accepted
  /// observation (Observation::delay_steps); same order.
  std::vector<int> client_delay_steps;
  int64_t chunks_served = 0;
  /// Refusals by reason; `malformed` includes the `bad_action_horizon` ones.
  int64_t malformed = 0, stale = 0, out_of_order = 0, unknown_client = 0, errors = 0;
  int64_t bad_action_horizon = 0;  ///< observations whose action_horizon was out of range
  int64_t over_capacity = 0;  ///< observations of new clients refused at max_clients (in unknown_client too)
  int64_t expired_clients = 0;  ///< clients whose state expired after client_idle_s
  /// Decisions whose observation history was built from the observations that arrived,
  /// because the observation carried fewer than To - 1 earlier steps (a sender without
  /// history, or obs_history below the policy's To - 1): loss could change them.
  int64_t history_from_arrivals = 0;
  int64_t latency_p50_us = 0;  ///< over the last 1000 chunks, microseconds
  int64_t latency_p99_us = 0;  ///< over the last 1000 chunks, microseconds
  int queue_depth = 0;         ///< decisions waiting
  int64_t batches = 0;         ///< batches evaluated since start
  BatchSizeStats batch_sizes;  ///< decisions per batch since the window was last restarted
};

/// The policy service core. Not thread-safe: one thread submits and serves.
class PolicyServer {
 public:
  /// `strong` (and `weak`, for contrast and bid) must outlive the server. Throws
  /// ConfigError or std::invalid_argument for bad settings.
  PolicyServer(ServerConfig config, const Policy& strong, const Policy* weak = nullptr);
  ~PolicyServer();
  PolicyServer(const PolicyServer&) = delete;
  PolicyServer& operator=(const PolicyServer&) = delete;

  /// Validates and records one observation received at `now_utime` (microseconds since the
  /// Unix epoch); queues a decision if it wants a chunk. A new episode id resets the
  /// client's history, and its prior once the decisions of the previous episode still
  /// queued are served (every queued decision is answered); a step-0 observation whose seq
  /// went back starts a new session of the client (a restarted simulator). Staleness
  /// compares the sender's utime with `now_utime`, so hosts need synchronized clocks (or
  /// max_obs_age_s = 0, e.g. for replayed logs). Returns why it was refused, or kNone.
  Rejection Submit(const ObservationInput& obs, int64_t now_utime);

  /// Decides the oldest queued decision of each client (up to max_batch clients) in one
  /// batched evaluation, and updates each client's prior. Threads (server.threads, T): a
  /// batch of n >= 8 requests (with T > 1) is split by requests into min(T, n / 4)
  /// shares, run by the calling thread and the server's T - 1 workers, each share's
  /// policy evaluation on the thread that runs it; a smaller batch is decided on the
  /// calling thread with a budget of T threads: the sampler draws a weak policy's
  /// candidates beside the strong ones (half the budget each), and each policy splits its
  /// columns over its budget in its own pool. Either way at most T threads compute, and
  /// the split never changes a chunk's bits. Call again while pending() > 0.
  /// `now_utime` (microseconds since the Unix epoch) is the batch's start; the latency
  /// counts from each decision's arrival to the end of the evaluation.
  std::vector<ChunkOutput> Serve(int64_t now_utime);

  /// Whether a batch should start at `now_utime`: decisions are pending and either
  /// max_batch clients are waiting, or no client answered since its last request is still
  /// expected, or the gather limits (gather_max_us since the oldest decision arrived,
  /// gather_gap_us since the last observation) are reached. Lockstep clients that were
  /// answered together then ask together and share one batch.
  bool ReadyToServe(int64_t now_utime) const;
  /// When ReadyToServe turns true at the latest without further arrivals, microseconds
  /// since the Unix epoch; meaningful while pending() > 0.
  int64_t GatherDeadline() const;
  /// Clients a batch starting at `now_utime` would wait for: answered and not asked again
  /// since, and answered recently: within twice the time the client took to ask again
  /// after its previous answer plus gather_gap_us (gather_max_us until it has asked again
  /// after an answer once), and never more than a second ago. A client that stopped asking is then soon
  /// no longer waited for.
  int expected(int64_t now_utime) const;

  /// The chunk that answered observation `seq` of `client_id`, if it was the client's
  /// last answer (for retransmitted observations); null otherwise.
  const ChunkOutput* LastAnswer(const std::string& client_id, int64_t seq) const;

  /// Decisions waiting.
  int pending() const { return static_cast<int>(queue_.size()); }
  /// A snapshot of the counters.
  ServerStats stats() const;
  /// Restarts the window of ServerStats::batch_sizes (e.g. after a status report).
  void RestartBatchWindow() { batch_window_.clear(); }
  /// Drops the state of every client silent for more than client_idle_s at `now_utime`
  /// (microseconds since the Unix epoch) with no decision queued. Submit calls it before
  /// refusing a new client at max_clients; the node calls it with each heartbeat.
  void ExpireIdleClients(int64_t now_utime);
  /// Counts an internal error reported by the node (e.g. a failed publish).
  void CountError() { ++errors_; }
  /// The settings.
  const ServerConfig& config() const { return config_; }
  /// What the sampler reports of its settings (beta, ema lambda, decay).
  const SamplerReport& sampler_report() const { return sampler_.report(); }

  /// The seed of the decision at `step` of an episode reset with `episode_seed`: replaying
  /// a stream gives the same chunks, and an episode's chunks do not depend on which
  /// client ran it or what ran before. Clients without a seed of their own (a real robot)
  /// should send a fresh one per episode.
  static uint64_t DecisionSeed(uint64_t base, int64_t episode_seed, int step);

  /// The largest valid action horizon h of this server's policy, H - To + 1.
  int max_action_horizon() const;

  /// The slices of `in.obs` named `keys`, concatenated in that order, into *out. False if
  /// a key is missing or the slices do not fit the vector. Thread-safe.
  static bool SelectKeys(const ObservationInput& in, const std::vector<std::string>& keys,
                         std::vector<double>* out);

 private:
  struct Client {
    int64_t session = 0;  // +1 per restart of the client
    int64_t episode_id = -1;
    int64_t last_seq = -1;
    int last_step = -1;
    std::deque<Eigen::VectorXd> history;  // newest at the back, at most To entries
    ClientState state;                    // the prior of episode (state_session, state_episode)
    int64_t state_session = -1;
    int64_t state_episode = -1;
    std::optional<ChunkOutput> last_answer;
    int queued = 0;               // decisions of this client in the queue
    bool awaited = false;         // answered since its last request, and nothing queued
    int64_t answered_utime = 0;   // end of the batch that answered it last
    int64_t think_us = -1;        // from an answer to its next request, last seen (-1: none)
    int64_t last_seen_utime = 0;  // arrival of its last accepted-for-state observation
    int delay_steps = 0;          // d its last accepted observation reported, control steps
  };
  struct Pending {
    std::string client_id;
    int64_t episode_id = 0;
    int64_t episode_seed = 0;
    int64_t seq = 0;
    int step = 0;
    int action_horizon = 0;
    int delay_steps = 0;  // d the observation reported, control steps
    int64_t session = 0;
    int64_t arrival_utime = 0;
    Eigen::MatrixXd history;  // O x To, oldest first
  };

  /// Decides `requests` split across the pool's threads (one call per share).
  std::vector<SamplerResult> DecideSplit(const std::vector<SamplerRequest>& requests);

  ServerConfig config_;
  const Policy& strong_;  // non-owning
  Sampler sampler_;
  int threads_ = 1;                  // server.threads resolved (0: one per core)
  std::unique_ptr<WorkerPool> pool_;  // threads_ - 1 workers; null with one thread
  std::map<std::string, Client> clients_;
  std::deque<Pending> queue_;
  int64_t chunks_served_ = 0;
  int64_t malformed_ = 0, stale_ = 0, out_of_order_ = 0, unknown_client_ = 0, errors_ = 0;
  int64_t bad_action_horizon_ = 0;
  int64_t history_from_arrivals_ = 0;
  int64_t over_capacity_ = 0, expired_clients_ = 0;
  std::deque<int64_t> latencies_;
  int64_t last_arrival_utime_ = 0; // when the last observation was submitted
  int64_t batches_ = 0;
  std::deque<int> batch_window_;   // decisions per batch since RestartBatchWindow(), bounded
};

}  // namespace sgad
