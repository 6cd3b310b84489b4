#pragma once

// The receiving half of LCM's udpm:// provider, read on the handling thread itself:
// `lcm.receive: direct`. LCM 1.3 receives on a thread of its own and hands each message
// over through a queue and a pipe (on the receiving side a select, a recvmsg, a pipe write
// and read, and two thread wake-ups per message); this reads the same multicast socket
// with one poll and one recvmmsg per burst of datagrams and dispatches them where they
// are read. The wire format is LCM's (short messages "LC02", fragments "LC03"), so a
// direct receiver hears any LCM sender, and LCM receivers hear whatever it is sent with.
// Sending: udpm_sender.h.
//
// Every datagram is hostile until it parses: lengths are checked before they are used,
// a message may be at most kUdpmMaxMessageBytes, and the fragments being put together are
// bounded in number and in bytes (the oldest is dropped first).

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sgad {

/// The largest message a direct receiver puts together from fragments, bytes (the
/// largest sgad message is far smaller).
constexpr size_t kUdpmMaxMessageBytes = 4u << 20;
/// Messages being put together from fragments at once (one per sender), at most.
constexpr size_t kUdpmMaxPartialMessages = 64;
/// Bytes held for messages being put together at once, at most (their sizes plus 9 bytes
/// per fragment of bookkeeping).
constexpr size_t kUdpmMaxPartialBytes = 16u << 20;
/// The longest channel name LCM sends, characters.
constexpr size_t kUdpmMaxChannel = 63;

/// A udpm:// URL's multicast group, port and options ("udpm://239.255.76.67:7667?ttl=0";
/// LCM's defaults where the URL says nothing). Plain data.
struct UdpmAddress {
  in_addr group{};       ///< multicast group (network byte order inside)
  uint16_t port = 7667;  ///< host byte order
  int ttl = 0;            ///< multicast time to live (0: the datagrams never leave the host)
  int recv_buf_size = 0;  ///< SO_RCVBUF to ask for, bytes; 0: the kernel's default
};

/// Parses a udpm:// URL with LCM 1.3's syntax and defaults. Stricter than LCM, which warns
/// and carries on: throws std::invalid_argument naming the URL and what is wrong (not udpm,
/// not a multicast group, a bad port, a bad ttl or recv_buf_size, an unknown option).
UdpmAddress ParseUdpmUrl(const std::string& url);

/// One complete message: its channel and payload (borrowed for the call), and when its
/// last datagram was read (microseconds since the Unix epoch).
struct UdpmMessage {
  const char* channel;
  const uint8_t* data;
  size_t size;
  int64_t recv_utime;
};

/// Called for every complete message; `wanted` tells the reassembler whether a channel has
/// subscribers (fragments of unwanted channels are not kept).
using UdpmDeliver = std::function<void(const UdpmMessage&)>;
using UdpmWanted = std::function<bool(const char* channel)>;

/// What a reassembler dropped, by reason. Plain counters.
struct UdpmDropCounts {
  int64_t malformed = 0;   ///< too short, bad magic, unterminated or long channel, bad sizes,
                           ///< a repeated, out-of-range or overlapping fragment (its message is dropped)
  int64_t too_large = 0;   ///< a fragmented message larger than kUdpmMaxMessageBytes
  int64_t incomplete = 0;  ///< a partial message abandoned (a newer one from its sender, or
                           ///< evicted to keep within the bounds)
  int64_t total() const { return malformed + too_large + incomplete; }
};

/// Turns LCM udpm datagrams into messages. Fragments are put together per sender
/// (address and port) and message sequence number, each fragment number at most once; a
/// message is delivered only when its fragments tile it exactly (no gap, no overlap), so no
/// byte of it is left unwritten. Memory is not zeroed: a claimed size costs nothing until
/// fragments arrive to fill it. Not thread-safe (one per receiving socket).
class UdpmReassembler {
 public:
  /// Parses one datagram from `from` read at `recv_utime`; calls `deliver` if it completes
  /// a message. Never throws for any bytes (exceptions from `deliver` pass through).
  void Add(const sockaddr_in& from, const uint8_t* datagram, size_t size, int64_t recv_utime,
           const UdpmWanted& wanted, const UdpmDeliver& deliver);
  /// Counts of dropped datagrams and messages.
  const UdpmDropCounts& drops() const { return drops_; }
  /// Messages being put together now.
  size_t partial_messages() const { return partial_.size(); }
  /// Bytes held for them (sizes plus fragment bookkeeping).
  size_t partial_bytes() const { return partial_bytes_; }

 private:
  struct Partial {
    uint32_t addr = 0;
    uint16_t port = 0;
    uint32_t seqno = 0;
    uint32_t size = 0;
    uint16_t fragments = 0;
    uint16_t received = 0;
    uint64_t filled = 0;  // bytes written so far
    size_t cost = 0;      // what it counts in partial_bytes(): size plus the fragment records
    std::string channel;
    std::unique_ptr<uint8_t[]> data;                     // `size` bytes, written by fragments
    std::vector<bool> have;                              // per fragment number
    std::vector<std::pair<uint32_t, uint32_t>> pieces;   // (offset, length) written
  };
  void AddFragment(const sockaddr_in& from, const uint8_t* datagram, size_t size,
                   int64_t recv_utime, const UdpmWanted& wanted, const UdpmDeliver& deliver);
  void Drop(std::list<Partial>::iterator it);

  std::list<Partial> partial_;  // most recently started first
  size_t partial_bytes_ = 0;
  UdpmDropCounts drops_;
};

/// A socket joined to a udpm:// group, read without a thread of its own. Not thread-safe:
/// one handling thread calls fd(), Receive() and drops().
class UdpmReceiver {
 public:
  /// Opens a UDP socket bound to the URL's port (shared with every other LCM process on
  /// the host, as LCM does) and joins its group. Throws std::invalid_argument for a bad URL
  /// (ParseUdpmUrl), std::runtime_error naming the URL and the call that failed (e.g. no
  /// multicast route).
  explicit UdpmReceiver(const std::string& url);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  /// The socket, readable when a datagram waits (for poll).
  int fd() const { return fd_; }
  /// Reads the datagrams waiting now, without blocking, at most `max_datagrams` (1..64),
  /// in one recvmmsg, and passes each complete message to `deliver`. Returns the datagrams
  /// read (0 if none waited). Throws std::runtime_error if the socket fails, and
  /// std::logic_error if called from inside `deliver` (the batch's buffers are in use).
  int Receive(int max_datagrams, const UdpmWanted& wanted, const UdpmDeliver& deliver);
  /// What the reassembler dropped.
  const UdpmDropCounts& drops() const { return reassembler_.drops(); }

 private:
  static constexpr int kBatch = 64;
  static constexpr size_t kDatagramBytes = 65536;
  int fd_ = -1;
  std::string url_;
  std::vector<uint8_t> buffers_;  // kBatch datagrams of kDatagramBytes
  UdpmReassembler reassembler_;
  bool receiving_ = false;  // inside Receive (re-entry is refused)
};

}  // namespace sgad
