#include "common/transport/transport.h"

#include "common/transport/udpm_receiver.h"
#include "common/transport/udpm_sender.h"

#include <poll.h>
#include <regex.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <unordered_map>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

namespace sgad {

std::string ResolveLcmUrl(const std::string& configured, std::string* source) {
  auto set_source = [source](const char* s) {
    if (source) *source = s;
  };
  if (!configured.empty()) {
    set_source("config");
    return configured;
  }
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) {
    set_source("LCM_DEFAULT_URL");
    return env;
  }
  set_source("LCM default");
  return kLcmBuiltinDefaultUrl;
}

int UdpmPort(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const size_t query = url.find('?');
  const std::string address = url.substr(7, query == std::string::npos ? std::string::npos : query - 7);
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon + 1 == address.size()) return -1;
  const std::string digits = address.substr(colon + 1);
  if (digits.size() > 5 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return -1;
  }
  return std::stoi(digits);
}

void CheckPublishUrl(const std::string& url, const std::string& url_source, const std::string& publish_url) {
  if (publish_url.empty() || publish_url == url) return;
  const std::string where = url_source == "config" ? "lcm.url" : url_source;
  if (url.rfind("udpm://", 0) != 0 || publish_url.rfind("udpm://", 0) != 0) {
    throw TransportError(fmt::format(
        "lcm.publish_url '{}' needs udpm:// here and in the URL it differs from ('{}', from {})",
        publish_url, url, where));
  }
  const int port = UdpmPort(url), publish_port = UdpmPort(publish_url);
  if (publish_port < 0) {
    throw TransportError(fmt::format("lcm.publish_url '{}' names no port (udpm://group:port)", publish_url));
  }
  if (port < 0 || port == publish_port) {
    throw TransportError(fmt::format(
        "lcm.publish_url '{}' must use another port than the URL it differs from ('{}', from {}): "
        "LCM 1.3 binds its receive socket to the port on every address, so another group on the "
        "same port still hears both",
        publish_url, url, where));
  }
}

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace internal {

void DecodeErrorLog::Reject(const WireProblem& problem) {
  constexpr size_t kMaxLoggedReasons = 32;
  if (logged_.count(problem.key) == 0) {
    if (logged_.size() < kMaxLoggedReasons) {
      logged_.insert(problem.key);
      spdlog::warn("channel '{}': dropped a message: {} (logged once per reason)", channel_,
                   problem.message);
    } else if (!saturated_) {
      saturated_ = true;
      spdlog::warn("channel '{}': more than {} distinct decode errors; further reasons are "
                   "counted, not logged", channel_, kMaxLoggedReasons);
    }
  }
  throw DecodeError(problem.message);
}

/// Frees a compiled channel pattern.
struct RegexFree {
  void operator()(regex_t* r) const {
    regfree(r);
    delete r;
  }
};

/// The LCM instance and the subscriptions of one Transport.
class LcmSession {
 public:
  struct Entry {
    SubscriptionId id = 0;
    std::string channel;
    RawHandler handler;
    lcm::Subscription* subscription = nullptr;  // non-owning; owned by lcm_ (receive "lcm")
    std::unique_ptr<regex_t, RegexFree> pattern;  // receive "direct", regex subscriptions
    SubscriptionStats stats;
    LcmSession* session = nullptr;  // non-owning back pointer
    std::unique_ptr<AuthVerifier> verifier;  // with a key only
    bool removed = false;  // unsubscribed from inside a handler; freed when Handle ends
  };

  LcmSession(std::string url, const LcmConfig& config)
      : url_(std::move(url)), queue_capacity_(config.queue_capacity), lcm_(url_) {
    if (!config.key_file.empty()) {
      key_ = std::make_unique<AuthKey>(LoadAuthKey(config.key_file));
      sealer_ = std::make_unique<AuthSealer>(*key_);
      max_clock_skew_us_ = static_cast<int64_t>(config.max_clock_skew_s * 1e6);
      max_auth_sessions_ = config.max_auth_sessions;
    }
    if (!lcm_.good()) {
      throw TransportError(fmt::format(
          "cannot open LCM at '{}'. For udpm:// a multicast route is needed, e.g. "
          "'ip route add 224.0.0.0/4 dev lo' on a single host",
          url_));
    }
    const bool udpm = url_.rfind("udpm://", 0) == 0;
    if (config.receive == "direct") {
      if (!udpm) {
        throw TransportError(fmt::format("lcm.receive 'direct' reads a udpm:// socket; '{}' is not udpm "
                                         "(use lcm.receive 'lcm')",
                                         url_));
      }
      // LCM's own receive socket and thread are never opened: lcm_ only sends.
      try {
        direct_ = std::make_unique<UdpmReceiver>(url_);
      } catch (const std::exception& e) {
        throw TransportError(e.what());
      }
      fd_ = direct_->fd();
    } else {
      fd_ = lcm_.getFileno();
    }
    if (fd_ < 0) throw TransportError(fmt::format("LCM at '{}' has no file descriptor", url_));
    // Send-only connections: never subscribed, so LCM opens no receive socket for them.
    const bool split = !config.publish_url.empty() && config.publish_url != url_;
    // Transport's constructor checked a split (CheckPublishUrl): both udpm, other ports.
    const int lanes = udpm ? config.publish_lanes : 1;
    const std::string& send_url = split ? config.publish_url : url_;
    lane_mutex_ = std::make_unique<std::mutex[]>(static_cast<size_t>(lanes));
    lane_sends_ = std::make_unique<std::atomic<int64_t>[]>(static_cast<size_t>(lanes));
    if (!split) lanes_.push_back(&lcm_);
    for (int i = static_cast<int>(lanes_.size()); i < lanes; ++i) {
      extra_lanes_.push_back(std::make_unique<lcm::LCM>(send_url));
      if (!extra_lanes_.back()->good()) {
        throw TransportError(fmt::format("cannot open publish lane {} of LCM at '{}'{}", i, send_url,
                                         split ? " (lcm.publish_url)" : ""));
      }
      lanes_.push_back(extra_lanes_.back().get());
    }
    publish_url_ = send_url;
    if (config.send == "direct") {
      if (!udpm) {
        throw TransportError(fmt::format("lcm.send 'direct' writes a udpm:// socket; '{}' is not udpm "
                                         "(use lcm.send 'lcm')",
                                         url_));
      }
      if (lanes != 1) {
        throw TransportError(fmt::format("lcm.send 'direct' sends on one socket of its own, in batches; "
                                         "lcm.publish_lanes must be 1 with it, not {}",
                                         lanes));
      }
      try {
        direct_send_ = std::make_unique<UdpmSender>(send_url);
      } catch (const std::exception& e) {
        throw TransportError(e.what());
      }
    }
  }

  ~LcmSession() {
    for (auto& [id, entry] : entries_) {
      removed_auth_ += entry->stats.auth;
      if (entry->subscription) lcm_.unsubscribe(entry->subscription);
    }
    const AuthCounts& a = removed_auth_;
    if (a.total() > 0) {
      spdlog::warn("lcm auth: dropped {} unauthenticated messages in all (missing {}, bad_mac {}, "
                   "replayed {}, too_old {}, clock_skew {})",
                   a.total(), a.missing, a.bad_mac, a.replayed, a.too_old, a.clock_skew);
    }
  }

  const std::string& url() const { return url_; }
  const std::string& publish_url() const { return publish_url_; }
  bool authenticated() const { return key_ != nullptr; }

  AuthCounts auth_rejections() const {
    AuthCounts a = removed_auth_;
    for (const auto& [id, entry] : entries_) a += entry->stats.auth;
    return a;
  }

  bool Publish(const std::string& channel, const void* data, size_t size) {
    if (sealer_) {
      thread_local std::vector<uint8_t> sealed;
      sealer_->Seal(channel, data, size, NowUtime(), sealed);
      data = sealed.data();
      size = sealed.size();
    }
    if (direct_send_ && UdpmSender::FitsOneDatagram(channel, size)) {
      const UdpmOutgoing m{&channel, static_cast<const uint8_t*>(data), size};
      return SendDirect(&m, 1) == 1;
    }
    return SendOnLane(channel, data, size);
  }

  int PublishBatch(const OutgoingMessage* messages, size_t n) {
    if (!direct_send_) {
      int sent = 0;
      for (size_t i = 0; i < n; ++i) {
        sent += Publish(messages[i].channel, messages[i].bytes.data(), messages[i].bytes.size()) ? 1 : 0;
      }
      return sent;
    }
    thread_local std::vector<std::vector<uint8_t>> sealed;
    if (sealer_) {
      if (sealed.size() < n) sealed.resize(n);
      const int64_t now = NowUtime();
      for (size_t i = 0; i < n; ++i) {
        sealer_->Seal(messages[i].channel, messages[i].bytes.data(), messages[i].bytes.size(), now, sealed[i]);
      }
    }
    // Runs of messages that fit one datagram go out in one system call each; a larger
    // message goes through LCM (fragmented) in its place in the order.
    thread_local std::vector<UdpmOutgoing> run;
    run.clear();
    int sent = 0;
    const auto flush = [&] {
      if (!run.empty()) sent += static_cast<int>(SendDirect(run.data(), run.size()));
      run.clear();
    };
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* data = sealer_ ? sealed[i].data() : messages[i].bytes.data();
      const size_t size = sealer_ ? sealed[i].size() : messages[i].bytes.size();
      if (UdpmSender::FitsOneDatagram(messages[i].channel, size)) {
        run.push_back({&messages[i].channel, data, size});
      } else {
        flush();
        sent += SendOnLane(messages[i].channel, data, size) ? 1 : 0;
      }
    }
    flush();
    return sent;
  }

  bool sends_direct() const { return direct_send_ != nullptr; }

  std::vector<int64_t> lane_sends() const {
    std::vector<int64_t> out;
    for (size_t i = 0; i < lanes_.size(); ++i) out.push_back(lane_sends_[i].load());
    return out;
  }

  int publish_lanes() const { return static_cast<int>(lanes_.size()); }

  SubscriptionId Subscribe(const std::string& channel, RawHandler handler,
                           const SubscribeOptions& options) {
    if (!options.regex) {
      const bool plain = !channel.empty() && std::all_of(channel.begin(), channel.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '-';
      });
      if (!plain) {
        throw std::invalid_argument(fmt::format(
            "channel '{}' is not a plain name (letters, digits, '_', '/', '-'); LCM reads "
            "subscription channels as regular expressions",
            channel));
      }
    } else {
      // LCM anchors the pattern and matches it as an extended regular expression.
      regex_t check;
      if (regcomp(&check, ("^" + channel + "$").c_str(), REG_EXTENDED | REG_NOSUB) != 0) {
        throw std::invalid_argument(
            fmt::format("channel pattern '{}' is not a regular expression", channel));
      }
      regfree(&check);
    }
    auto entry = std::make_unique<Entry>();
    entry->id = next_id_++;
    entry->channel = channel;
    entry->handler = std::move(handler);
    entry->session = this;
    if (key_) entry->verifier = std::make_unique<AuthVerifier>(*key_, max_clock_skew_us_, max_auth_sessions_);
    if (direct_) {
      // Matched here as LCM matches: the whole channel name against the pattern.
      if (options.regex) {
        auto* pattern = new regex_t;
        if (regcomp(pattern, ("^" + channel + "$").c_str(), REG_EXTENDED | REG_NOSUB) != 0) {
          delete pattern;
          throw std::invalid_argument(fmt::format("channel pattern '{}' is not a regular expression", channel));
        }
        entry->pattern.reset(pattern);
      }
      match_cache_.clear();
    } else {
      entry->subscription = lcm_.subscribeFunction(channel, &LcmSession::Dispatch, entry.get());
      if (entry->subscription == nullptr) {
        throw TransportError(fmt::format("LCM refused a subscription to '{}'", channel));
      }
      const int capacity = options.queue_capacity > 0 ? options.queue_capacity : queue_capacity_;
      entry->subscription->setQueueCapacity(capacity);
    }
    const SubscriptionId id = entry->id;
    entries_.emplace(id, std::move(entry));
    return id;
  }

  void Unsubscribe(SubscriptionId id) {
    auto it = entries_.find(id);
    if (it == entries_.end()) return;
    removed_auth_ += it->second->stats.auth;
    match_cache_.clear();
    if (handling_) {
      // From inside a handler the entry may be the one running: it is marked (never called
      // again) and LCM's subscription removed when Handle ends (LCM 1.3 leaks one removed
      // during its own dispatch).
      it->second->removed = true;
      unsubscribed_.push_back(std::move(it->second));
      entries_.erase(it);
      return;
    }
    if (it->second->subscription) lcm_.unsubscribe(it->second->subscription);
    entries_.erase(it);
  }

  int Handle(std::chrono::milliseconds timeout, int max_messages) {
    if (handling_) {
      // LCM would abort; direct receive's buffers hold the batch being dispatched.
      throw std::logic_error("Transport::Handle called from inside a message handler on " + url_);
    }
    // Subscriptions removed by handlers are freed when the call ends (see Unsubscribe).
    struct Guard {
      LcmSession& session;
      explicit Guard(LcmSession& s) : session(s) { session.handling_ = true; }
      ~Guard() {
        session.handling_ = false;
        for (auto& entry : session.unsubscribed_) {
          if (entry->subscription) session.lcm_.unsubscribe(entry->subscription);
        }
        session.unsubscribed_.clear();
      }
    } guard(*this);
    pollfd pfd{fd_, POLLIN, 0};
    const int64_t timeout_ms = std::max<int64_t>(0, timeout.count());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    int handled = 0;
    while (handled < max_messages) {
      // Until something is dispatched, wait out the rest of the timeout (direct receive
      // also reads datagrams that dispatch nothing: other channels, fragments).
      int wait_ms = 0;
      if (handled == 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        wait_ms = static_cast<int>(std::max<int64_t>(0, left.count()));
      }
      const int ready = ::poll(&pfd, 1, wait_ms);
      if (ready < 0) {
        if (errno == EINTR) return handled;
        throw TransportError(fmt::format("poll on LCM fd failed: {}", std::strerror(errno)));
      }
      if (ready == 0) break;
      if (pfd.revents & (POLLERR | POLLNVAL)) {
        throw TransportError(fmt::format("LCM fd {} reports an error", fd_));
      }
      if (direct_) {
        const int delivered = ReceiveDirect(max_messages - handled);
        handled += delivered;
        // Datagrams that dispatch nothing (other channels, fragments) end the call once
        // something was dispatched, or once the timeout is over: never a busy loop.
        if (delivered == 0 && (handled > 0 || std::chrono::steady_clock::now() >= deadline)) break;
      } else {
        if (lcm_.handle() != 0) throw TransportError("lcm handle() failed on " + url_);
        ++handled;
      }
      if (pending_) {
        std::exception_ptr e = std::move(pending_);
        pending_ = nullptr;
        std::rethrow_exception(e);
      }
    }
    return handled;
  }

  const Entry& Find(SubscriptionId id) const {
    auto it = entries_.find(id);
    if (it == entries_.end()) throw std::out_of_range(fmt::format("no subscription {}", id));
    return *it->second;
  }

  int64_t publish_errors() const { return publish_errors_.load(); }

 private:
  /// Sends through direct_send_ (held under its mutex); counts refusals as publish errors,
  /// logged once per reason.
  size_t SendDirect(const UdpmOutgoing* messages, size_t n) {
    std::lock_guard<std::mutex> lock(direct_send_mutex_);
    const size_t sent = direct_send_->Send(messages, n);
    lane_sends_[0] += static_cast<int64_t>(n);
    if (sent < n) {
      publish_errors_ += static_cast<int64_t>(n - sent);
      if (direct_send_->last_error() != last_send_error_) {
        last_send_error_ = direct_send_->last_error();
        spdlog::warn("lcm send on '{}' refused {} of {} messages: {}", publish_url_, n - sent, n,
                     last_send_error_);
      }
    }
    return sent;
  }

  /// Sends through an LCM connection.
  bool SendOnLane(const std::string& channel, const void* data, size_t size) {
    // The first free lane; if every lane is sending, wait for the first.
    for (size_t i = 0; i < lanes_.size(); ++i) {
      std::unique_lock<std::mutex> lock(lane_mutex_[i], std::try_to_lock);
      if (lock.owns_lock()) return Send(i, channel, data, size);
    }
    std::lock_guard<std::mutex> lock(lane_mutex_[0]);
    return Send(0, channel, data, size);
  }

  /// Sends on lane `i`, whose mutex the caller holds.
  bool Send(size_t i, const std::string& channel, const void* data, size_t size) {
    ++lane_sends_[i];
    if (lanes_[i]->publish(channel, data, static_cast<unsigned int>(size)) != 0) {
      ++publish_errors_;
      return false;
    }
    return true;
  }

  // Called by LCM from C frames: nothing may escape.
  static void Dispatch(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                       Entry* entry) {
    DispatchBytes(entry, channel, static_cast<const uint8_t*>(rbuf->data), rbuf->data_size, rbuf->recv_utime);
  }

  /// The subscriptions whose channel or pattern matches `channel` (cached per channel
  /// name, the cache bounded: hostile senders can name any number of channels).
  const std::vector<Entry*>& Matches(const char* channel) {
    auto it = match_cache_.find(channel);
    if (it != match_cache_.end()) return it->second;
    constexpr size_t kMaxCachedChannels = 4096;
    if (match_cache_.size() >= kMaxCachedChannels) match_cache_.clear();
    std::vector<Entry*> matches;
    for (auto& [id, entry] : entries_) {
      const bool match = entry->pattern ? regexec(entry->pattern.get(), channel, 0, nullptr, 0) == 0
                                        : entry->channel == channel;
      if (match) matches.push_back(entry.get());
    }
    return match_cache_.emplace(channel, std::move(matches)).first->second;
  }

  /// Reads what waits on the direct socket (at most `max_datagrams`, so at most as many
  /// messages) and dispatches every complete message to its subscriptions, in the order
  /// they were made. Returns the messages dispatched. A handler that throws does not stop
  /// the others of the same read (they are already off the socket); Handle then throws
  /// the first failure.
  int ReceiveDirect(int max_datagrams) {
    int delivered = 0;
    direct_->Receive(
          max_datagrams, [this](const char* channel) { return !Matches(channel).empty(); },
          [this, &delivered](const UdpmMessage& m) {
            const std::string channel(m.channel);
            std::vector<SubscriptionId> ids;
            for (const Entry* entry : Matches(m.channel)) ids.push_back(entry->id);
            bool any = false;
            for (SubscriptionId id : ids) {
              // Looked up again: a handler may have unsubscribed a later one.
              auto it = entries_.find(id);
              if (it == entries_.end()) continue;
              DispatchBytes(it->second.get(), channel, m.data, m.size, m.recv_utime);
              any = true;
            }
            if (any) ++delivered;
          });
    return delivered;
  }

  static void DispatchBytes(Entry* entry, const std::string& channel, const uint8_t* data, size_t size,
                            int64_t recv_utime) {
    if (entry->removed) return;  // unsubscribed by a handler earlier in this Handle
    LcmSession* self = entry->session;
    if (entry->verifier) {
      const AuthReject r = entry->verifier->Open(channel, data, size, recv_utime, &size);
      if (r != AuthReject::kNone) {
        CountRejection(*entry, channel, r);
        return;
      }
    }
    ++entry->stats.received;
    try {
      const MessageInfo info{channel, recv_utime, size};
      entry->handler(data, size, info);
    } catch (const DecodeError& e) {
      ++entry->stats.decode_errors;
      entry->stats.last_error = e.what();
      if (!entry->verifier && HasAuthTrailer(data, size)) {
        entry->stats.last_error += " (the bytes end in an authentication trailer: the sender has a "
                                   "deployment key and this process has no lcm.key_file)";
      }
    } catch (const std::exception& e) {
      ++entry->stats.handler_errors;
      entry->stats.last_error = e.what();
      self->Defer(channel, e.what());
    } catch (...) {
      ++entry->stats.handler_errors;
      entry->stats.last_error = "unknown exception";
      self->Defer(channel, "unknown exception");
    }
  }

  /// Counts a message authentication dropped; logs the first of each reason per
  /// subscription and then every power of ten.
  static void CountRejection(Entry& entry, const std::string& channel, AuthReject reason) noexcept {
    entry.stats.auth.Count(reason);
    const int64_t n = entry.stats.auth.Of(reason);
    int64_t p = 1;
    while (p < n && p <= std::numeric_limits<int64_t>::max() / 10) p *= 10;
    if (p != n) return;
    try {
      entry.stats.last_error = fmt::format("unauthenticated message dropped: {}", AuthRejectName(reason));
      spdlog::warn("lcm auth: dropped a message on '{}' (subscription '{}'): {}; {} so far for this "
                   "reason (logged at 1, 10, 100, ...)",
                   channel, entry.channel, AuthRejectName(reason), n);
    } catch (...) {
    }
  }

  void Defer(const std::string& channel, const std::string& what) noexcept {
    if (pending_) return;  // keep the first failure of this dispatch
    try {
      pending_ = std::make_exception_ptr(
          HandlerError(fmt::format("handler for channel '{}' threw: {}", channel, what)));
    } catch (...) {
      pending_ = std::current_exception();
    }
  }

  std::string url_;
  int queue_capacity_;
  lcm::LCM lcm_;
  std::unique_ptr<UdpmReceiver> direct_;  // receive "direct" only
  std::unique_ptr<UdpmSender> direct_send_;  // send "direct" only
  std::mutex direct_send_mutex_;             // held while direct_send_ sends
  std::string last_send_error_;              // the last reason logged (under direct_send_mutex_)
  std::unordered_map<std::string, std::vector<Entry*>> match_cache_;  // direct: channel -> subscriptions
  bool handling_ = false;                           // inside Handle (re-entry is refused)
  std::vector<std::unique_ptr<Entry>> unsubscribed_;  // removed by handlers, freed after Handle
  int fd_ = -1;
  std::string publish_url_;                           // where the lanes send
  std::vector<lcm::LCM*> lanes_;                      // lcm_ (unless split), then the send-only lanes
  std::vector<std::unique_ptr<lcm::LCM>> extra_lanes_;  // owned send-only connections
  std::unique_ptr<std::mutex[]> lane_mutex_;           // one per lane, held while sending
  std::unique_ptr<std::atomic<int64_t>[]> lane_sends_;  // sends per lane
  SubscriptionId next_id_ = 1;
  std::map<SubscriptionId, std::unique_ptr<Entry>> entries_;
  std::exception_ptr pending_;
  std::atomic<int64_t> publish_errors_{0};
  std::unique_ptr<AuthKey> key_;        // with a key only
  std::unique_ptr<AuthSealer> sealer_;  // with a key only
  int64_t max_clock_skew_us_ = 0;
  int max_auth_sessions_ = 0;
  AuthCounts removed_auth_;             // counts of subscriptions already removed
};

}  // namespace internal

Transport::Transport(const LcmConfig& config) {
  ValidateConfig(config);
  std::string source;
  const std::string url = ResolveLcmUrl(config.url, &source);
  CheckPublishUrl(url, source, config.publish_url);
  session_ = std::make_unique<internal::LcmSession>(url, config);
}

Transport::~Transport() = default;

const std::string& Transport::url() const { return session_->url(); }

const std::string& Transport::publish_url() const { return session_->publish_url(); }

bool Transport::PublishRaw(const std::string& channel, const void* data, size_t size) {
  return session_->Publish(channel, data, size);
}

int Transport::PublishBatch(const std::vector<OutgoingMessage>& messages) {
  return session_->PublishBatch(messages.data(), messages.size());
}

bool Transport::sends_direct() const { return session_->sends_direct(); }

SubscriptionId Transport::SubscribeRaw(const std::string& channel, RawHandler handler,
                                       const SubscribeOptions& options) {
  return session_->Subscribe(channel, std::move(handler), options);
}

void Transport::Unsubscribe(SubscriptionId id) { session_->Unsubscribe(id); }

int Transport::Handle(std::chrono::milliseconds timeout, int max_messages) {
  return session_->Handle(timeout, max_messages);
}

SubscriptionStats Transport::stats(SubscriptionId id) const { return session_->Find(id).stats; }

int64_t Transport::publish_errors() const { return session_->publish_errors(); }

int Transport::publish_lanes() const { return session_->publish_lanes(); }

std::vector<int64_t> Transport::lane_sends() const { return session_->lane_sends(); }

bool Transport::authenticated() const { return session_->authenticated(); }

AuthCounts Transport::auth_rejections() const { return session_->auth_rejections(); }

}  // namespace sgad
