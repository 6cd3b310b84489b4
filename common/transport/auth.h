#pragma once

// Authenticated LCM messages with a deployment key shared by every process of a
// deployment (a group key).
//
// Wire format. An authenticated message is the LCM payload exactly as its type encodes
// it, followed by a fixed trailer of kAuthTrailerBytes:
//
//   offset  size  field
//        0     4  magic "sgA1"
//        4     8  session id, little-endian: random, one per sending Transport
//       12     8  sequence number, little-endian: +1 per message of that session, from 0
//       20     8  send time, little-endian, microseconds since the Unix epoch
//       28    32  MAC: keyed BLAKE2b-256 (libsodium crypto_generichash) over a domain tag,
//                 the channel name and the payload (each length-prefixed) and bytes 0..27
//
// Because the payload comes first and is unchanged, every LCM decoder that reads a
// message from its start (lcm-spy, lcm-logplayer's consumers, Java/Python decoders) still
// reads it as its type and ignores the trailer; our own receivers verify and strip the
// trailer before any decoder sees the bytes. Nothing is encrypted.
//
// A receiver accepts a message only if its MAC verifies, its send time is within
// max_clock_skew of the receiver's clock, and its (session, seq) was not accepted before:
// each session has a sliding window of kAuthReplayWindow sequence numbers; a bounded
// number of sessions is tracked, the least recently heard one is evicted first, and a
// session the receiver does not know must be newer than every message it accepted from
// an evicted session (so eviction does not reopen a replay).

#include <array>
#include <atomic>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace sgad {

/// Bytes of a deployment key.
inline constexpr size_t kAuthKeyBytes = 32;
/// Bytes the authentication trailer adds to every message.
inline constexpr size_t kAuthTrailerBytes = 60;
/// Sequence numbers per session a receiver remembers (the replay window).
inline constexpr int64_t kAuthReplayWindow = 1024;

/// A deployment key: 32 secret bytes. Plain value; thread-safe to read.
struct AuthKey {
  std::array<uint8_t, kAuthKeyBytes> bytes{};  ///< the secret
};

/// Reads a key file: 32 bytes as 64 hex digits or as base64 (surrounding whitespace
/// ignored). Throws std::invalid_argument naming the file if it cannot be read, is not a
/// regular file, is readable or writable by group or others (it must be mode 0600 or
/// stricter), or does not hold exactly 32 bytes. The key itself is never printed.
/// Thread-safe.
AuthKey LoadAuthKey(const std::string& path);

/// Writes a fresh random key (libsodium randombytes_buf) to `path` as 64 hex digits and a
/// newline, created with mode 0600. Refuses an existing file unless `overwrite`. Throws
/// std::invalid_argument naming the path on failure. Thread-safe.
void WriteAuthKeyFile(const std::string& path, bool overwrite);

/// Why a receiver dropped a message.
enum class AuthReject {
  kNone = 0,     ///< accepted
  kMissing,      ///< no authentication trailer (unauthenticated sender)
  kBadMac,       ///< the MAC does not verify: forged, tampered, other channel, other key
  kReplayed,     ///< its (session, seq) was accepted before
  kTooOld,       ///< its seq is behind its session's window, or it predates an eviction
  kClockSkew,    ///< its send time is further from the receiver's clock than allowed
};

/// The reason's name as counted and logged: "missing", "bad_mac", "replayed", "too_old",
/// "clock_skew" ("none" for kNone). Thread-safe.
const char* AuthRejectName(AuthReject reason);

/// Messages dropped by authentication, by reason. Plain values.
struct AuthCounts {
  int64_t missing = 0;     ///< AuthReject::kMissing
  int64_t bad_mac = 0;     ///< AuthReject::kBadMac
  int64_t replayed = 0;    ///< AuthReject::kReplayed
  int64_t too_old = 0;     ///< AuthReject::kTooOld
  int64_t clock_skew = 0;  ///< AuthReject::kClockSkew

  /// Adds one message dropped for `reason` (kNone adds nothing).
  void Count(AuthReject reason);
  /// The count of one reason (0 for kNone).
  int64_t Of(AuthReject reason) const;
  /// Every dropped message.
  int64_t total() const { return missing + bad_mac + replayed + too_old + clock_skew; }
  /// Adds another set of counts.
  AuthCounts& operator+=(const AuthCounts& o);
};

/// The fields of a trailer, as read back by a receiver.
struct AuthTrailer {
  uint64_t session = 0;  ///< sender's session id
  int64_t seq = 0;       ///< sender's sequence number
  int64_t utime = 0;     ///< send time, microseconds since the Unix epoch
};

/// Appends trailers for one sending session. Thread-safe: Seal may be called from any
/// number of threads (sequence numbers come from an atomic counter).
class AuthSealer {
 public:
  /// A sealer with a fresh random session id (libsodium randombytes_buf).
  explicit AuthSealer(const AuthKey& key);
  /// A sealer with a given session id and first sequence number (for tests).
  AuthSealer(const AuthKey& key, uint64_t session, int64_t first_seq);

  /// Writes payload + trailer for `channel` into `out` (resized to size +
  /// kAuthTrailerBytes), stamped with `send_utime` (microseconds since the Unix epoch)
  /// and the next sequence number. Returns the sequence number used.
  int64_t Seal(const std::string& channel, const void* payload, size_t size, int64_t send_utime,
               std::vector<uint8_t>& out);

  /// This sender's session id.
  uint64_t session() const { return session_; }

 private:
  AuthKey key_;
  uint64_t session_;
  std::atomic<int64_t> next_seq_;
};

/// Verifies trailers for one receiver (one subscription): MAC, clock and replay window.
/// Not thread-safe; use it from the handling thread.
class AuthVerifier {
 public:
  /// `max_clock_skew_us` > 0: the largest |receive time - send time| accepted;
  /// `max_sessions` >= 1: sessions tracked before the least recently heard is evicted.
  AuthVerifier(const AuthKey& key, int64_t max_clock_skew_us, int max_sessions);

  /// Checks `size` bytes received on `channel` at `now_utime`. On kNone, `payload_size`
  /// receives the size without the trailer and `trailer` (optional) its fields, and the
  /// (session, seq) is marked seen; on any other result nothing changes.
  AuthReject Open(const std::string& channel, const uint8_t* data, size_t size, int64_t now_utime,
                  size_t* payload_size, AuthTrailer* trailer = nullptr);

  /// Sessions currently tracked (at most max_sessions).
  size_t sessions() const { return sessions_.size(); }
  /// Sessions evicted so far to stay within max_sessions.
  int64_t evictions() const { return evictions_; }

 private:
  /// What is remembered of one sending session.
  struct Session {
    int64_t highest = 0;                    // highest seq accepted
    std::bitset<kAuthReplayWindow> seen;    // bit d: seq highest - d accepted
    int64_t max_utime = 0;                  // latest send time accepted
    int64_t last_heard = 0;                 // receive time of the last accepted message
  };

  AuthKey key_;
  int64_t max_clock_skew_us_;
  size_t max_sessions_;
  std::unordered_map<uint64_t, Session> sessions_;
  int64_t eviction_floor_utime_ = std::numeric_limits<int64_t>::min();  // unknown sessions must be sent after this
  int64_t evictions_ = 0;
};

/// True if the last kAuthTrailerBytes of `data` start with the trailer's magic, i.e. the
/// bytes look authenticated (nothing is verified). Thread-safe.
bool HasAuthTrailer(const uint8_t* data, size_t size);

}  // namespace sgad
