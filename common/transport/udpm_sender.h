#pragma once

// The sending half of LCM's udpm:// provider, for `lcm.send: direct`. LCM 1.3 sends each
// message with its own locked sendmsg; this sends a batch of messages (a service's chunks
// after one batch of decisions) in one sendmmsg, from a socket of its own. The datagrams
// are LCM's short messages ("LC02", a sequence number, the channel, the payload), so any
// LCM receiver hears them; messages too large for one datagram are left to LCM (its
// fragments), which the caller checks with FitsOneDatagram.

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace sgad {

/// The largest channel name plus NUL plus payload LCM 1.3 sends in one datagram on Linux,
/// bytes; larger messages are fragmented.
constexpr size_t kUdpmShortMessageMax = 65499;

/// One message to send: its channel and payload, borrowed for the call. Plain data.
struct UdpmOutgoing {
  const std::string* channel = nullptr;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

/// A UDP socket that sends to a udpm:// URL's group and port with its ttl, multicast loop
/// on (other processes of the host hear it, as with LCM). Not thread-safe: its owner
/// serializes the calls.
class UdpmSender {
 public:
  /// The most messages one system call sends.
  static constexpr size_t kMaxBatch = 64;

  /// Opens the socket. Throws std::invalid_argument for a bad URL (ParseUdpmUrl), and
  /// std::runtime_error naming the URL and the call that failed.
  explicit UdpmSender(const std::string& url);
  ~UdpmSender();
  UdpmSender(const UdpmSender&) = delete;
  UdpmSender& operator=(const UdpmSender&) = delete;

  /// True if a message on `channel` with `size` payload bytes is one LCM datagram and
  /// the channel is one LCM sends (at most 63 characters, no NUL).
  static bool FitsOneDatagram(const std::string& channel, size_t size);

  /// Sends messages[0..n) in order, at most kMaxBatch per system call, waiting while the
  /// socket's send buffer is full (as LCM does). Each must FitsOneDatagram
  /// (std::invalid_argument otherwise, before anything is sent). Returns how many were
  /// sent: a message the kernel refuses is skipped and the others still go
  /// (`last_error()` says why).
  size_t Send(const UdpmOutgoing* messages, size_t n);

  /// The reason of the most recent refused send (strerror), empty if none.
  const std::string& last_error() const { return last_error_; }
  /// Messages sent since construction (each has its own sequence number).
  uint32_t sent() const { return seqno_; }

 private:
  int fd_ = -1;
  std::string url_;
  sockaddr_in dest_{};
  uint32_t seqno_ = 0;
  std::string last_error_;
};

}  // namespace sgad
