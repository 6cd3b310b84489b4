#pragma once

// The LCM transport: the only code in selfgad that includes LCM's runtime headers.
// Components talk to it through typed Publish/Subscribe and a poll()-based Handle loop.
// Message types are the lcm-gen classes of lcmtypes/ (encode/decode only).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/check/check.h"
#include "common/config/config.h"
#include "common/transport/auth.h"
#include "common/transport/lcm_config.h"
#include "common/transport/wire_check.h"

namespace sgad {

/// LCM's built-in default provider, used when neither config nor environment name one.
inline constexpr const char* kLcmBuiltinDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

/// The URL an LcmConfig resolves to: `configured` if not empty, else $LCM_DEFAULT_URL if
/// set and not empty, else LCM's default. `source` (optional) receives "config",
/// "LCM_DEFAULT_URL" or "LCM default". Thread-safe.
std::string ResolveLcmUrl(const std::string& configured, std::string* source = nullptr);

/// The port of a udpm:// URL ("udpm://group:port?options"), or -1 for another provider
/// or a URL without one. LCM 1.3 binds a udpm receive socket to its port on every
/// address, so two udpm URLs are apart only if their ports differ. Thread-safe.
int UdpmPort(const std::string& url);

/// Checks LcmConfig::publish_url against the resolved `url` (whose origin ResolveLcmUrl
/// put in `url_source`): empty or equal to `url` is no split; otherwise both must be
/// udpm:// with ports that differ. Throws TransportError naming lcm.publish_url.
/// Thread-safe.
void CheckPublishUrl(const std::string& url, const std::string& url_source, const std::string& publish_url);

/// Transport failure: LCM could not be opened, or polling failed.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A message handler threw. Raised by Transport::Handle after LCM's dispatch returned.
class HandlerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bytes that are not a valid message of the subscribed type. Thrown by decoders inside a
/// subscription; the transport counts it as a decode error, never propagates it.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Metadata of one received message.
struct MessageInfo {
  std::string channel;  ///< the channel it arrived on
  int64_t recv_utime;   ///< receive time, microseconds since the Unix epoch
  size_t size;          ///< encoded size, bytes (without the authentication trailer, with a key)
};

/// Counters of one subscription. Plain values, copied out of the transport.
struct SubscriptionStats {
  int64_t received = 0;        ///< messages dispatched to the subscription (authenticated ones, with a key)
  int64_t decode_errors = 0;   ///< messages that failed to decode (DecodeError)
  int64_t handler_errors = 0;  ///< handler calls that threw anything else
  std::string last_error;      ///< reason of the most recent error, empty if none
  AuthCounts auth;             ///< with a key: messages dropped before the handler, by reason
};

/// Options of one subscription.
struct SubscribeOptions {
  /// Queue capacity in messages; 0 uses LcmConfig::queue_capacity.
  int queue_capacity = 0;
  /// Treat the channel as a regular expression (e.g. ".*" for a logger). Otherwise the
  /// channel must be a plain name of [A-Za-z0-9_/-] characters.
  bool regex = false;
};

/// One encoded message to publish: its channel and bytes (Transport::Encode). Plain data.
struct OutgoingMessage {
  std::string channel;
  std::vector<uint8_t> bytes;
};

/// Identifies a subscription of one Transport.
using SubscriptionId = int;

/// Raw handler: the bytes of one message. May throw DecodeError or anything else; the
/// transport catches both (see Transport::Handle).
using RawHandler = std::function<void(const uint8_t* data, size_t size, const MessageInfo& info)>;

namespace internal {
class LcmSession;

/// Logs the decode errors of one subscription, once per reason (WireProblem::key), and
/// turns them into DecodeError. At most a fixed number of distinct reasons is logged per
/// subscription; later new reasons are counted but not logged. One thread (the handling
/// thread of the subscription's Transport).
class DecodeErrorLog {
 public:
  /// `channel` names the subscription in the log.
  explicit DecodeErrorLog(std::string channel) : channel_(std::move(channel)) {}
  /// Logs `problem` if its reason is new, then throws DecodeError with its message.
  [[noreturn]] void Reject(const WireProblem& problem);

 private:
  std::string channel_;
  std::set<std::string> logged_;
  bool saturated_ = false;
};
}  // namespace internal

/// One LCM connection with typed publish/subscribe.
///
/// Thread-safety: Publish and PublishBatch may be called from any thread, also while
/// another thread is in Handle; with LcmConfig::publish_lanes > 1 (udpm://) that many publish at once.
/// Subscribe, Unsubscribe, Handle and stats are for one thread (the handling thread);
/// handlers run on it, inside Handle.
class Transport {
 public:
  /// Opens LCM at the URL `config` resolves to. Throws TransportError if LCM is not good
  /// (for udpm this usually means a missing multicast route), std::invalid_argument if
  /// config.key_file is set but not a usable key file (see LoadAuthKey).
  explicit Transport(const LcmConfig& config);
  ~Transport();
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  /// The URL in use, after resolution.
  const std::string& url() const;
  /// The URL messages are sent on: LcmConfig::publish_url when set, else url().
  const std::string& publish_url() const;

  /// Encodes and publishes `msg`. Returns false (and counts a publish error) if LCM
  /// refused it; delivery is best effort either way. Throws std::invalid_argument, naming
  /// the field, if an array of `msg` does not hold as many entries as its length field
  /// says (see WireSizeProblem): nothing is encoded or sent then.
  template <typename Msg>
  bool Publish(const std::string& channel, const Msg& msg) {
    const OutgoingMessage m = Encode(channel, msg);
    return PublishRaw(m.channel, m.bytes.data(), m.bytes.size());
  }

  /// Encodes `msg` for `channel`, for PublishBatch; throws like Publish. Thread-safe.
  template <typename Msg>
  static OutgoingMessage Encode(const std::string& channel, const Msg& msg) {
    const std::string problem = WireSizeProblem(msg);
    SGAD_THROW_UNLESS(problem.empty(), "cannot publish on " + channel + ": " + problem);
    const int size = msg.getEncodedSize();
    OutgoingMessage m{channel, std::vector<uint8_t>(static_cast<size_t>(size))};
    if (msg.encode(m.bytes.data(), 0, size) != size) {
      throw std::logic_error("lcm encode failed for channel " + channel);
    }
    return m;
  }

  /// Publishes encoded messages, as PublishRaw would one by one; with LcmConfig::send
  /// "direct", those that fit one datagram go out in order in one system call per up to
  /// 64, and a larger one through LCM's fragments from another socket (so receivers may
  /// see it out of that order). Returns how many were sent (the others count as publish
  /// errors).
  int PublishBatch(const std::vector<OutgoingMessage>& messages);
  /// True with LcmConfig::send "direct".
  bool sends_direct() const;

  /// Subscribes `handler` to messages of type Msg on `channel`. Bytes that are not exactly
  /// one Msg never reach the handler: they are checked against Msg's wire schema before
  /// the generated decoder sees them (see wire_check.h), anything the decoder throws is
  /// caught, and either way the message counts as a decode error of the subscription,
  /// logged once per reason.
  template <typename Msg>
  SubscriptionId Subscribe(const std::string& channel,
                           std::function<void(const Msg&, const MessageInfo&)> handler,
                           const SubscribeOptions& options = {}) {
    if (!HasWireSchema(Msg::getTypeName())) {
      throw std::logic_error("no wire schema for LCM type " + std::string(Msg::getTypeName()));
    }
    auto log = std::make_shared<internal::DecodeErrorLog>(channel);
    return SubscribeRaw(
        channel,
        [handler = std::move(handler), log](const uint8_t* data, size_t size, const MessageInfo& info) {
          Msg msg;
          WireProblem problem;
          if (!CheckWire(data, size, Msg::getHash(), Msg::getTypeName(), &problem)) {
            log->Reject(problem);
          }
          int used = -1;
          try {
            used = msg.decode(data, 0, static_cast<int>(size));
          } catch (const std::exception& e) {
            log->Reject({std::string(Msg::getTypeName()) + ": decoder threw",
                         std::string(Msg::getTypeName()) + ": decoder threw: " + e.what()});
          } catch (...) {
            log->Reject({std::string(Msg::getTypeName()) + ": decoder threw",
                         std::string(Msg::getTypeName()) + ": decoder threw a non-standard exception"});
          }
          if (used < 0) {
            log->Reject({std::string(Msg::getTypeName()) + ": cannot decode",
                         "cannot decode " + std::string(Msg::getTypeName())});
          }
          if (static_cast<size_t>(used) != size) {
            log->Reject({std::string(Msg::getTypeName()) + ": trailing bytes",
                         std::string(Msg::getTypeName()) + ": " +
                             std::to_string(size - static_cast<size_t>(used)) + " trailing bytes"});
          }
          handler(msg, info);
        },
        options);
  }

  /// Publishes raw bytes; with a key (LcmConfig::key_file), followed by their
  /// authentication trailer. Returns false (and counts a publish error) if LCM refused them.
  bool PublishRaw(const std::string& channel, const void* data, size_t size);
  /// Subscribes a raw handler; see Subscribe. With a key, only messages whose trailer
  /// verifies (MAC, clock, replay window) reach it, without their trailer; the others are
  /// counted in SubscriptionStats::auth and logged (the first of each reason per
  /// subscription, then at every power of ten). Throws std::invalid_argument for a channel
  /// name with regex metacharacters when options.regex is false.
  SubscriptionId SubscribeRaw(const std::string& channel, RawHandler handler,
                              const SubscribeOptions& options = {});
  /// Removes a subscription; its handler is not called again. Also from inside a handler
  /// (its own or another's): the subscription is then freed when Handle returns.
  void Unsubscribe(SubscriptionId id);

  /// Waits up to `timeout` for messages, then dispatches every message already waiting
  /// (at most `max_messages`). Returns the number dispatched (0 on timeout). If a handler
  /// threw, the remaining messages stay queued and HandlerError is thrown with the
  /// channel and the reason (with lcm.receive "direct", the other messages read in the same
  /// system call are dispatched first: they are already off the socket). Interrupted waits
  /// (EINTR) return 0. Not from inside a handler (std::logic_error).
  int Handle(std::chrono::milliseconds timeout, int max_messages = 1000);

  /// Counters of one subscription. Throws std::out_of_range for an unknown id.
  SubscriptionStats stats(SubscriptionId id) const;
  /// Publishes that LCM refused since start.
  int64_t publish_errors() const;
  /// LCM connections that send (LcmConfig::publish_lanes for udpm://, else 1).
  int publish_lanes() const;
  /// Messages sent on each lane since start (lane 0 is the receiving connection unless
  /// LcmConfig::publish_url is set to a URL other than url()).
  /// Thread-safe.
  std::vector<int64_t> lane_sends() const;
  /// True if messages are authenticated (a key file is configured).
  bool authenticated() const;
  /// With a key: messages dropped by authentication since start, over every subscription
  /// (also removed ones), by reason. Zero without a key.
  AuthCounts auth_rejections() const;

 private:
  std::unique_ptr<internal::LcmSession> session_;
};

/// The current time, microseconds since the Unix epoch, for `utime` fields. Thread-safe.
int64_t NowUtime();

}  // namespace sgad
