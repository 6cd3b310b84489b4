#pragma once

// sgad-top's receiver: subscribes on a Transport to the policy status heartbeats, the
// observations and chunks of every simulator client, the episode events and the process
// config announcements, and feeds them to a TopModel. It only listens (publishes
// nothing). With a deployment key in the LCM config it verifies every message as every
// other receiver does; bad bytes and handler failures are counted, never fatal.

#include <chrono>
#include <cstdint>
#include <vector>

#include "clients/top/top_config.h"
#include "clients/top/top_model.h"
#include "common/transport/handle_guard.h"
#include "common/transport/transport.h"

namespace sgad {

/// The limits of `config` as TopModel takes them.
TopLimits LimitsOf(const TopConfig& config);

/// Listens on a Transport and keeps a TopModel. Not thread-safe: use it on the
/// transport's handling thread.
class TopMonitor {
 public:
  /// Subscribes on `transport` (which must outlive the monitor) with the channels of
  /// `config`. Throws std::invalid_argument for bad limits or channel names.
  TopMonitor(const TopConfig& config, Transport& transport);
  ~TopMonitor();
  TopMonitor(const TopMonitor&) = delete;
  TopMonitor& operator=(const TopMonitor&) = delete;

  /// Waits up to `timeout` for messages and dispatches those waiting; returns how many.
  /// A handler failure is counted and survived.
  int Poll(std::chrono::milliseconds timeout);
  /// Drops expired entries and returns the rows at `now_utime`, with the monitor's own
  /// reception counters filled in.
  TopSnapshot Snapshot(int64_t now_utime);
  /// The model (read-only).
  const TopModel& model() const { return model_; }

 private:
  TopConfig config_;
  Transport& transport_;
  TopModel model_;
  std::vector<SubscriptionId> subscriptions_;
  HandlerErrorCount handler_errors_;
};

}  // namespace sgad
