#pragma once

// A seeded user-space network emulator (for kernels without sch_netem, and for anyone who
// wants loss or delay without root on the link): a hub between several LCM connections
// ("ports", e.g. one multicast group for the policy host and one for the simulators)
// that forwards every message heard on one port to every other port, dropping each copy
// with probability `loss` drawn from a generator seeded by the caller, and sending each
// `delay` after it was heard. Put each side on its own port and every message between
// them crosses the hub, so every message type is lost or delayed alike. Bytes are
// forwarded unchanged (authentication trailers included: the relay holds no key). The
// hub's own copies come back on the port it sent them to (multicast and memq loop back)
// and are recognised and not forwarded again. sgad-relay (main.cc) runs it as a process;
// sgad-rollout starts one for `network_delay_ms`.

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "common/transport/transport.h"

namespace sgad {

/// Counters of a relay. Plain data.
struct RelayStats {
  int64_t received = 0;   ///< messages heard from senders (own copies not counted)
  int64_t forwarded = 0;  ///< copies sent on to another port
  int64_t dropped = 0;    ///< copies dropped by the loss draw
  int64_t echoes = 0;     ///< own copies heard back and ignored
  int64_t early = 0;      ///< delayed copies sent before their time (the queue was full)
};

/// The hub. Not thread-safe: one thread calls Pump. Holds a copy of every message in
/// flight for `delay`, at most `max_delayed` of them (beyond that the oldest is sent at
/// once, before its time, and counted as `early`), so memory stays bounded.
class Relay {
 public:
  /// Copies held for their delay at most, by default.
  static constexpr size_t kMaxDelayed = 100000;
  /// Forwards between `ports` (at least two; they must outlive the relay). Each copy is
  /// dropped with probability `loss` (0..1) drawn from a generator seeded with `seed`,
  /// and sent `delay` after it was heard (0: at once). Throws std::invalid_argument for
  /// fewer than two ports, a loss outside [0, 1], a negative delay or max_delayed 0.
  Relay(std::vector<Transport*> ports, double loss, uint64_t seed,
        std::chrono::microseconds delay = std::chrono::microseconds(0),
        size_t max_delayed = kMaxDelayed);
  ~Relay();
  Relay(const Relay&) = delete;
  Relay& operator=(const Relay&) = delete;

  /// Handles every port for up to `timeout` in all, forwards what arrived and sends the
  /// delayed copies that are due. Returns the messages heard from senders.
  int Pump(std::chrono::milliseconds timeout);
  /// The counters so far.
  const RelayStats& stats() const { return stats_; }

 private:
  struct Copy {
    std::chrono::steady_clock::time_point due;
    size_t port;
    std::string channel;
    std::vector<uint8_t> bytes;
  };
  void Heard(size_t port, const uint8_t* data, size_t size, const MessageInfo& info);
  void Send(const Copy& c);
  void SendDue();

  std::vector<Transport*> ports_;
  std::vector<SubscriptionId> subs_;
  double loss_;
  std::chrono::microseconds delay_;
  size_t max_delayed_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<std::map<uint64_t, int>> expected_echoes_;  // per port: hash -> copies sent there
  std::deque<Copy> delayed_;
  RelayStats stats_;
};

}  // namespace sgad
