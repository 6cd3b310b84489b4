#include "common/transport/udpm_receiver.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace sgad {
namespace {

constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr size_t kShortHeader = 8;            // magic, seqno
constexpr size_t kLongHeader = 20;            // magic, seqno, size, offset, fragment no, count

uint32_t Be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint16_t Be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

/// The length of the NUL-terminated channel at `p` within `n` bytes (0 for an empty name,
/// which LCM accepts too), or -1 if it is not terminated there or longer than LCM allows.
long ChannelLength(const uint8_t* p, size_t n) {
  const size_t limit = std::min(n, kUdpmMaxChannel + 1);
  const void* nul = std::memchr(p, 0, limit);
  if (nul == nullptr) return -1;
  return static_cast<const uint8_t*>(nul) - p;
}

int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

[[noreturn]] void BadUrl(const std::string& url, const std::string& why) {
  throw std::invalid_argument(fmt::format("udpm URL '{}': {}", url, why));
}

/// A non-negative decimal (or 0x hex) integer, as LCM's strtol(…, 0) reads it; -1 if not.
long ParseCount(const std::string& s, long max) {
  if (s.empty()) return -1;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 0);
  if (errno != 0 || end != s.c_str() + s.size() || v < 0 || v > max) return -1;
  return v;
}

}  // namespace

UdpmAddress ParseUdpmUrl(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) BadUrl(url, "not a udpm:// URL");
  const size_t query = url.find('?');
  std::string address = url.substr(7, query == std::string::npos ? std::string::npos : query - 7);
  if (address.empty()) address = "239.255.76.67:7667";
  UdpmAddress out;
  const size_t colon = address.find(':');
  const std::string group = address.substr(0, colon);
  if (inet_aton(group.c_str(), &out.group) == 0) BadUrl(url, fmt::format("'{}' is not an IPv4 address", group));
  if (!IN_MULTICAST(ntohl(out.group.s_addr))) {
    BadUrl(url, fmt::format("'{}' is not a multicast group (224.0.0.0/4)", group));
  }
  if (colon != std::string::npos) {
    const long port = ParseCount(address.substr(colon + 1), 65535);
    if (port < 0) BadUrl(url, fmt::format("'{}' is not a port (0..65535)", address.substr(colon + 1)));
    out.port = static_cast<uint16_t>(port);
  }
  if (query == std::string::npos) return out;
  const std::string options = url.substr(query + 1);
  size_t begin = 0;
  while (begin <= options.size()) {
    size_t end = options.find('&', begin);
    if (end == std::string::npos) end = options.size();
    const std::string option = options.substr(begin, end - begin);
    begin = end + 1;
    if (option.empty()) continue;
    const size_t eq = option.find('=');
    const std::string key = option.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : option.substr(eq + 1);
    if (key == "ttl") {
      const long ttl = ParseCount(value, 255);
      if (ttl < 0) BadUrl(url, fmt::format("ttl '{}' is not in 0..255", value));
      out.ttl = static_cast<int>(ttl);
    } else if (key == "recv_buf_size") {
      const long v = ParseCount(value, 1L << 30);
      if (v < 0) BadUrl(url, fmt::format("recv_buf_size '{}' is not a byte count", value));
      out.recv_buf_size = static_cast<int>(v);
    } else if (key != "transmit_only") {
      BadUrl(url, fmt::format("unknown option '{}' (udpm options: ttl, recv_buf_size)", key));
    }
  }
  return out;
}

void UdpmReassembler::Add(const sockaddr_in& from, const uint8_t* datagram, size_t size,
                          int64_t recv_utime, const UdpmWanted& wanted, const UdpmDeliver& deliver) {
  if (size < kShortHeader) {
    ++drops_.malformed;
    return;
  }
  const uint32_t magic = Be32(datagram);
  if (magic == kMagicLong) {
    AddFragment(from, datagram, size, recv_utime, wanted, deliver);
    return;
  }
  if (magic != kMagicShort) {
    ++drops_.malformed;
    return;
  }
  const uint8_t* body = datagram + kShortHeader;
  const size_t body_size = size - kShortHeader;
  const long channel_len = ChannelLength(body, body_size);
  if (channel_len < 0) {
    ++drops_.malformed;
    return;
  }
  const char* channel = reinterpret_cast<const char*>(body);
  if (!wanted(channel)) return;
  const size_t offset = static_cast<size_t>(channel_len) + 1;
  deliver(UdpmMessage{channel, body + offset, body_size - offset, recv_utime});
}

void UdpmReassembler::AddFragment(const sockaddr_in& from, const uint8_t* datagram, size_t size,
                                  int64_t recv_utime, const UdpmWanted& wanted,
                                  const UdpmDeliver& deliver) {
  if (size < kLongHeader) {
    ++drops_.malformed;
    return;
  }
  const uint32_t seqno = Be32(datagram + 4);
  const uint32_t msg_size = Be32(datagram + 8);
  const uint32_t offset = Be32(datagram + 12);
  const uint16_t number = Be16(datagram + 16);
  const uint16_t count = Be16(datagram + 18);
  const uint8_t* piece = datagram + kLongHeader;
  size_t piece_size = size - kLongHeader;
  // LCM's fragments each carry at least one byte of the message.
  if (count == 0 || number >= count || count > std::max<uint32_t>(msg_size, 1)) {
    ++drops_.malformed;
    return;
  }
  if (msg_size > kUdpmMaxMessageBytes) {
    ++drops_.too_large;
    return;
  }
  const uint32_t addr = from.sin_addr.s_addr;
  const uint16_t port = from.sin_port;
  auto it = partial_.begin();
  while (it != partial_.end() && !(it->addr == addr && it->port == port)) ++it;
  // One message per sender at a time (LCM sends a message's fragments together): another
  // sequence number or size abandons the one in progress.
  if (it != partial_.end() && (it->seqno != seqno || it->size != msg_size || it->fragments != count)) {
    ++drops_.incomplete;
    Drop(it);
    it = partial_.end();
  }
  if (number == 0) {
    const long channel_len = ChannelLength(piece, piece_size);
    if (channel_len < 0) {
      ++drops_.malformed;
      return;
    }
    if (it == partial_.end()) {
      const char* channel = reinterpret_cast<const char*>(piece);
      if (!wanted(channel)) return;
      // Bound what is held: evict the oldest partial messages first.
      // What it holds: the message, and the record of the fragments written.
      const size_t cost = msg_size + size_t{count} * (sizeof(std::pair<uint32_t, uint32_t>) + 1);
      while (!partial_.empty() &&
             (partial_.size() >= kUdpmMaxPartialMessages || partial_bytes_ + cost > kUdpmMaxPartialBytes)) {
        ++drops_.incomplete;
        Drop(std::prev(partial_.end()));
      }
      Partial p;
      p.addr = addr;
      p.port = port;
      p.seqno = seqno;
      p.size = msg_size;
      p.fragments = count;
      p.channel.assign(channel, static_cast<size_t>(channel_len));
      p.data.reset(new uint8_t[std::max<uint32_t>(msg_size, 1)]);  // not zeroed: see Partial
      p.have.assign(count, false);
      p.pieces.reserve(count);
      p.cost = cost;
      partial_bytes_ += cost;
      partial_.push_front(std::move(p));
      it = partial_.begin();
    } else if (it->have[0]) {
      ++drops_.malformed;  // a repeated first fragment
      return;
    }
    piece += channel_len + 1;
    piece_size -= static_cast<size_t>(channel_len) + 1;
  }
  if (it == partial_.end()) return;  // a later fragment of a message not started (or unwanted)
  if (it->have[number] || uint64_t{offset} + piece_size > it->size) {
    ++drops_.malformed;
    Drop(it);
    return;
  }
  if (piece_size > 0) std::memcpy(it->data.get() + offset, piece, piece_size);
  it->have[number] = true;
  it->filled += piece_size;
  it->pieces.emplace_back(offset, static_cast<uint32_t>(piece_size));
  if (++it->received < it->fragments) return;
  // Every fragment is in: the pieces must tile [0, size) exactly, or some byte was never
  // written (a hole) while another was written twice.
  Partial done = std::move(*it);
  partial_bytes_ -= done.cost;
  partial_.erase(it);
  std::sort(done.pieces.begin(), done.pieces.end());
  uint64_t end = 0;
  for (const auto& [start, length] : done.pieces) {
    if (start != end) break;
    end += length;
  }
  if (end != done.size || done.filled != done.size) {
    ++drops_.malformed;
    return;
  }
  deliver(UdpmMessage{done.channel.c_str(), done.data.get(), done.size, recv_utime});
}

void UdpmReassembler::Drop(std::list<Partial>::iterator it) {
  partial_bytes_ -= it->cost;
  partial_.erase(it);
}

UdpmReceiver::UdpmReceiver(const std::string& url) : url_(url) {
  const UdpmAddress address = ParseUdpmUrl(url);
  const auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format("udpm receive socket for '{}': {} failed: {}{}", url, what, why,
                                         std::strcmp(what, "IP_ADD_MEMBERSHIP") == 0
                                             ? " (a multicast route is needed, e.g. 'ip route add "
                                               "224.0.0.0/4 dev lo' on a single host)"
                                             : ""));
  };
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) fail("socket");
  const int one = 1;
  // Like LCM: every process on the host binds the port and hears the group.
  if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) < 0) fail("SO_REUSEADDR");
  if (address.recv_buf_size > 0 &&
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &address.recv_buf_size, sizeof(address.recv_buf_size)) < 0) {
    fail("SO_RCVBUF");
  }
  sockaddr_in bind_addr{};
  bind_addr.sin_family = AF_INET;
  bind_addr.sin_addr.s_addr = htonl(INADDR_ANY);
  bind_addr.sin_port = htons(address.port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&bind_addr), sizeof(bind_addr)) < 0) fail("bind");
  ip_mreq membership{};
  membership.imr_multiaddr = address.group;
  membership.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &membership, sizeof(membership)) < 0) {
    fail("IP_ADD_MEMBERSHIP");
  }
  buffers_.resize(static_cast<size_t>(kBatch) * kDatagramBytes);
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

int UdpmReceiver::Receive(int max_datagrams, const UdpmWanted& wanted, const UdpmDeliver& deliver) {
  if (receiving_) {
    throw std::logic_error(fmt::format("udpm receive on '{}': called from inside a message handler", url_));
  }
  struct Guard {
    bool& flag;
    explicit Guard(bool& f) : flag(f) { flag = true; }
    ~Guard() { flag = false; }
  } guard(receiving_);
  const int n_max = std::max(1, std::min(max_datagrams, kBatch));
  mmsghdr headers[kBatch];
  iovec vectors[kBatch];
  sockaddr_in from[kBatch];
  for (int i = 0; i < n_max; ++i) {
    vectors[i].iov_base = buffers_.data() + static_cast<size_t>(i) * kDatagramBytes;
    vectors[i].iov_len = kDatagramBytes;
    std::memset(&headers[i], 0, sizeof(headers[i]));
    headers[i].msg_hdr.msg_name = &from[i];
    headers[i].msg_hdr.msg_namelen = sizeof(from[i]);
    headers[i].msg_hdr.msg_iov = &vectors[i];
    headers[i].msg_hdr.msg_iovlen = 1;
  }
  const int n = ::recvmmsg(fd_, headers, static_cast<unsigned>(n_max), MSG_DONTWAIT, nullptr);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    throw std::runtime_error(fmt::format("udpm receive on '{}': recvmmsg failed: {}", url_, std::strerror(errno)));
  }
  const int64_t now = NowUs();
  for (int i = 0; i < n; ++i) {
    // A datagram cut to the buffer is not LCM's (its datagrams fit in 64 KiB).
    if (headers[i].msg_hdr.msg_flags & MSG_TRUNC) continue;
    reassembler_.Add(from[i], static_cast<const uint8_t*>(vectors[i].iov_base), headers[i].msg_len, now, wanted,
                     deliver);
  }
  return n;
}

}  // namespace sgad
