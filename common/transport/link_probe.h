#pragma once

// Link probing over LCM: an echo side answers ping_t probes, a probe side sends a
// sequence of them and measures loss and round-trip time. sgad-ping is built on this;
// it is how a user checks that the hosts of a LAN (or namespaces) reach each other.

#include <chrono>
#include <cstdint>
#include <string>

#include "common/transport/transport.h"

namespace sgad {

/// Channel probes are sent on.
inline constexpr const char* kPingChannel = "SGAD_PING";
/// Channel echoes are returned on.
inline constexpr const char* kPongChannel = "SGAD_PONG";

/// Answers every probe on kPingChannel with an echo on kPongChannel, while the owner
/// drives transport.Handle(). Not thread-safe; lives on the handling thread.
class PingEcho {
 public:
  /// Subscribes on `transport` (which must outlive this) and answers as `responder_id`.
  PingEcho(Transport& transport, std::string responder_id);
  ~PingEcho();
  PingEcho(const PingEcho&) = delete;
  PingEcho& operator=(const PingEcho&) = delete;

  /// Probes answered so far.
  int64_t echoed() const { return echoed_; }

 private:
  Transport& transport_;
  std::string id_;
  SubscriptionId subscription_;
  int64_t echoed_ = 0;
};

/// Settings of one probe run.
struct ProbeOptions {
  std::string sender_id;         ///< id written into each probe
  std::string responder_id;      ///< count echoes only from this responder; empty: any
  int count = 300;               ///< probes to send
  double rate_hz = 500.0;        ///< probes per second
  int payload_bytes = 64;        ///< padding per probe, bytes
  std::chrono::milliseconds connect_timeout{5000};  ///< wait for a first echo before sending
  std::chrono::milliseconds drain_timeout{2000};    ///< wait for late echoes after the last probe
};

/// Outcome of one probe run.
struct ProbeReport {
  bool connected = false;   ///< a responder answered the warm-up probes
  int64_t sent = 0;         ///< probes sent
  int64_t received = 0;     ///< distinct probes echoed by the expected responder
  int64_t lost = 0;         ///< sent - received
  int64_t duplicates = 0;   ///< echoes of a probe already echoed
  int64_t out_of_order = 0; ///< echoes that arrived after an echo of a later probe
  int64_t rtt_p50_us = 0;   ///< median round-trip time, microseconds
  int64_t rtt_p99_us = 0;   ///< 99th percentile round-trip time, microseconds
  int64_t rtt_max_us = 0;   ///< largest round-trip time, microseconds

  /// One line of JSON with every field.
  std::string ToJson() const;
};

/// Sends probes on `transport` and collects echoes, driving transport.Handle() itself
/// (other subscriptions of the transport are served meanwhile). Throws
/// std::invalid_argument for bad options. Not thread-safe.
ProbeReport RunProbe(Transport& transport, const ProbeOptions& options);

}  // namespace sgad
