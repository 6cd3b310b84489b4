#pragma once

// The LCM connection settings shared by every process, as a config struct with no
// dependency on LCM itself (programs that only write configs include this alone).

#include <string>

#include "common/config/config.h"

namespace sgad {

/// LCM settings shared by every process. Plain data; thread-safe to read.
struct LcmConfig {
  /// Provider URL, e.g. "udpm://239.255.76.67:7667?ttl=1" or "memq://". Empty: the
  /// LCM_DEFAULT_URL environment variable, then LCM's default.
  std::string url;
  /// Messages buffered per subscription before LCM drops new ones (LCM's default is 30).
  int queue_capacity = 256;
  /// Deployment key file (made by sgad-keygen; mode 0600). Empty: messages are neither
  /// authenticated when sent nor checked when received. Set: every message sent carries
  /// an authentication trailer, and every message received without a valid one is
  /// dropped before any handler (common/transport/auth.h).
  std::string key_file;
  /// With a key: the largest difference between a message's send time and the
  /// receiver's clock that is accepted, seconds. Hosts need clocks synchronized this well.
  double max_clock_skew_s = 2.0;
  /// With a key: sending sessions (processes) each subscription remembers for replay
  /// detection before the least recently heard one is evicted.
  int max_auth_sessions = 256;
  /// udpm:// only: LCM connections that send. LCM serializes the sends of one connection,
  /// so with N lanes up to N threads publish at once (Transport::Publish picks a free
  /// lane); lanes after the first only send and never receive (with publish_url set, every
  /// lane only sends, on publish_url). Other providers use one
  /// (memq:// delivers only within its own connection).
  int publish_lanes = 1;
  /// udpm:// only: where messages are sent, when not `url`. Empty (the default) or equal
  /// to `url`: sent on `url`. Set to a URL on another port (LCM 1.3 receives a port's
  /// datagrams of every group, so another group on the same port is refused): the
  /// publish lanes send there and `url` only receives, so a process hears only the
  /// traffic addressed to it. A service with url A and publish_url B serves clients with
  /// url B and publish_url A; each socket then receives half the datagrams it would on
  /// one URL. Tools that hear and answer both sides need one URL (sgad-rollout refuses
  /// it; an sgad-logger, an sgad-spy hear only the URL they listen on).
  std::string publish_url;
  /// How messages are received: "lcm" (the default: LCM's own receive thread, which hands
  /// each message to the handling thread through a queue of queue_capacity per
  /// subscription and a pipe) or "direct" (udpm:// only: the handling thread reads the
  /// socket itself, up to 64 waiting datagrams per system call, and dispatches as it
  /// reads; the kernel's socket buffer, `recv_buf_size` in the URL, is then the only
  /// queue, and datagrams that arrive while it is full are lost). Same wire format, the
  /// same checks either way; direct refuses URL options LCM would warn about and ignore.
  std::string receive = "lcm";
  /// How messages are sent: "lcm" (the default: each through LCM's own locked sendmsg)
  /// or "direct" (udpm:// only: from a socket of the transport's own, and a batch of
  /// messages, such as a service's chunks after one batch of decisions, in one sendmmsg
  /// per 64; needs publish_lanes 1). The same datagrams either way (LCM's short
  /// messages; a message too large for one datagram still goes through LCM, fragmented).
  /// Like receive "direct", it refuses URL options LCM would warn about and ignore.
  std::string send = "lcm";

  /// Lists the fields for config loading (common/config/config.h).
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("url", url);
    a.Field("queue_capacity", queue_capacity, InRange(1, 1 << 20));
    a.Field("key_file", key_file);
    a.Field("max_clock_skew_s", max_clock_skew_s, InRange(0.001, 86400.0));
    a.Field("max_auth_sessions", max_auth_sessions, InRange(1, 1 << 20));
    a.Field("publish_lanes", publish_lanes, InRange(1, 16));
    a.Field("publish_url", publish_url);
    a.Field("receive", receive, OneOf({"lcm", "direct"}));
    a.Field("send", send, OneOf({"lcm", "direct"}));
  }
};

}  // namespace sgad
