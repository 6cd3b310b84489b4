#pragma once

// The policy service on LCM: observations in on SGAD_OBS_<client>, action chunks out on
// SGAD_ACT_<client>, a 1 Hz status heartbeat on SGAD_POLICY_STATUS and the effective
// config on SGAD_CONFIG. Only translation lives here; the decisions are PolicyServer's.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.h"
#include "common/pool/worker_pool.h"
#include "common/transport/channels.h"
#include "common/transport/handle_guard.h"
#include "common/transport/transport.h"
#include "service/lcm/policy_node_config.h"
#include "service/server/policy_server.h"

namespace sgad {

/// Serves a PolicyServer over a Transport. Not thread-safe except Stop(); run it on
/// one thread. Handlers never throw into LCM: bad input is counted, logged once per
/// client and reason, and survived.
class PolicyNode {
 public:
  /// Subscribes on `transport`; `strong` and `weak` (may be null) must outlive the node.
  /// `config_yaml` is the effective config, published on the config channel.
  PolicyNode(const PolicyNodeConfig& config, Transport& transport, const Policy& strong,
             const Policy* weak, std::string config_yaml);
  ~PolicyNode();
  PolicyNode(const PolicyNode&) = delete;
  PolicyNode& operator=(const PolicyNode&) = delete;

  /// Waits up to `timeout` for observations, serves every decision they queued, and
  /// publishes the heartbeat when due. Returns the number of chunks published.
  int SpinOnce(std::chrono::milliseconds timeout);
  /// Spins until Stop() is called (e.g. from a signal handler).
  void Run();
  /// Asks Run() to return. Async-signal-safe.
  void Stop() { stop_.store(true); }

  /// The status heartbeat fields as they would be published now.
  ServerStats stats() const;
  /// Publishes the heartbeat now (and the effective config every tenth heartbeat, so a
  /// logger started later still records it).
  void PublishStatus();

 private:
  /// Submits an observation that arrived for `channel_client` (its channel's suffix).
  void Accept(const ObservationInput& obs, const std::string& channel_client);
  void LogOnce(const std::string& client, const std::string& reason);

  void PublishConfig();
  /// The chunk message of `o` as message `seq`. Reads only const state (several threads
  /// build the chunks of one batch).
  ActionChunk ChunkMessage(const ChunkOutput& o, int64_t seq) const;
  /// Publishes a batch's chunks: with lcm.send "direct", encoded and sent together
  /// (Transport::PublishBatch); else one by one, split in contiguous runs over the publish
  /// pool's threads when lcm.publish_lanes > 1. Counts refusals; returns the number
  /// published.
  int PublishBatch(const std::vector<ChunkOutput>& outputs);

  PolicyNodeConfig config_;
  Transport& transport_;
  const Policy& strong_;  // non-owning
  PolicyServer server_;
  std::unique_ptr<WorkerPool> publish_pool_;  // lcm.publish_lanes - 1 workers; null for one
  std::atomic<bool> encode_error_logged_{false};  // a chunk that could not be encoded was logged
  std::string config_yaml_;
  SubscriptionId subscription_;
  int64_t start_utime_;
  int64_t next_status_utime_;
  int64_t chunk_seq_ = 0, status_seq_ = 0, config_seq_ = 0;
  int64_t channel_mismatch_ = 0;
  HandlerErrorCount handler_errors_;  // handler errors survived (also in the subscription stats)
  std::set<std::pair<std::string, std::string>> logged_;
  bool warned_history_ = false;  // the history-from-arrivals warning was logged
  std::atomic<bool> stop_{false};
};

}  // namespace sgad
