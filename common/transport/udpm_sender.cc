#include "common/transport/udpm_sender.h"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "common/transport/udpm_receiver.h"

namespace sgad {
namespace {

constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"

void PutBe32(uint32_t v, uint8_t* p) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}

}  // namespace

UdpmSender::UdpmSender(const std::string& url) : url_(url) {
  const UdpmAddress address = ParseUdpmUrl(url);
  const auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format("udpm send socket for '{}': {} failed: {}", url, what, why));
  };
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  const unsigned char ttl = static_cast<unsigned char>(address.ttl);
  if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl)) < 0) fail("IP_MULTICAST_TTL");
  const unsigned char loop = 1;
  if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop)) < 0) fail("IP_MULTICAST_LOOP");
  dest_.sin_family = AF_INET;
  dest_.sin_addr = address.group;
  dest_.sin_port = htons(address.port);
}

UdpmSender::~UdpmSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpmSender::FitsOneDatagram(const std::string& channel, size_t size) {
  return channel.size() <= kUdpmMaxChannel && channel.find('\0') == std::string::npos &&
         size <= kUdpmShortMessageMax - channel.size() - 1;
}

size_t UdpmSender::Send(const UdpmOutgoing* messages, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (messages[i].channel == nullptr || !FitsOneDatagram(*messages[i].channel, messages[i].size)) {
      throw std::invalid_argument(fmt::format(
          "udpm send on '{}': message {} of the batch does not fit one datagram (channel of at most {} "
          "characters, channel + 1 + payload at most {} bytes)",
          url_, i, kUdpmMaxChannel, kUdpmShortMessageMax));
    }
  }
  uint8_t headers[kMaxBatch][8];
  iovec vectors[kMaxBatch][3];
  mmsghdr batch[kMaxBatch];
  size_t done = 0;  // messages sent or refused
  size_t sent = 0;
  while (done < n) {
    const size_t count = std::min(kMaxBatch, n - done);
    for (size_t j = 0; j < count; ++j) {
      const UdpmOutgoing& m = messages[done + j];
      PutBe32(kMagicShort, headers[j]);
      PutBe32(seqno_ + static_cast<uint32_t>(j), headers[j] + 4);
      vectors[j][0] = {headers[j], sizeof(headers[j])};
      vectors[j][1] = {const_cast<char*>(m.channel->c_str()), m.channel->size() + 1};
      vectors[j][2] = {const_cast<uint8_t*>(m.data), m.size};
      std::memset(&batch[j], 0, sizeof(batch[j]));
      batch[j].msg_hdr.msg_name = &dest_;
      batch[j].msg_hdr.msg_namelen = sizeof(dest_);
      batch[j].msg_hdr.msg_iov = vectors[j];
      batch[j].msg_hdr.msg_iovlen = 3;
    }
    const int r = ::sendmmsg(fd_, batch, static_cast<unsigned>(count), 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      // The first message of the call was refused: it is lost (as one LCM sendmsg would
      // be, its sequence number used), and the rest go on.
      last_error_ = std::strerror(errno);
      ++seqno_;
      ++done;
      continue;
    }
    // Fewer than `count` when the kernel stopped part way: the next call sends the rest
    // or refuses the one it stopped at.
    seqno_ += static_cast<uint32_t>(r);
    sent += static_cast<size_t>(r);
    done += static_cast<size_t>(r);
  }
  return sent;
}

}  // namespace sgad
