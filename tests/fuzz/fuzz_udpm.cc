// libFuzzer target: the direct udpm receiver's datagram parser and fragment reassembly.
// The bytes are a stream of datagrams, each [sender byte][16-bit big-endian length][bytes],
// fed to one UdpmReassembler as if read from up to 256 senders. Drops are fine; a crash,
// a sanitizer report, a delivered message outside its bounds or held fragments beyond
// the limits are not.

#include <arpa/inet.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/check/check.h"
#include "common/transport/udpm_receiver.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  sgad::UdpmReassembler reassembler;
  const sgad::UdpmWanted wanted = [](const char* channel) { return channel[0] != 'X'; };
  uint64_t checksum = 0;
  const sgad::UdpmDeliver deliver = [&](const sgad::UdpmMessage& m) {
    const size_t channel = std::strlen(m.channel);
    SGAD_DEMAND(channel <= sgad::kUdpmMaxChannel);  // empty names are accepted, as LCM does
    SGAD_DEMAND(m.channel[0] != 'X');
    SGAD_DEMAND(m.size <= sgad::kUdpmMaxMessageBytes);
    for (size_t i = 0; i < m.size; ++i) checksum += m.data[i];  // every byte readable
  };
  size_t pos = 0;
  while (pos + 3 <= size) {
    const uint8_t sender = data[pos];
    const size_t length = std::min<size_t>((size_t{data[pos + 1]} << 8) | data[pos + 2], size - pos - 3);
    pos += 3;
    sockaddr_in from{};
    from.sin_family = AF_INET;
    from.sin_addr.s_addr = htonl(0x7f000001);
    from.sin_port = htons(static_cast<uint16_t>(1000 + sender));
    reassembler.Add(from, data + pos, length, 0, wanted, deliver);
    pos += length;
    SGAD_DEMAND(reassembler.partial_messages() <= sgad::kUdpmMaxPartialMessages);
    SGAD_DEMAND(reassembler.partial_bytes() <= sgad::kUdpmMaxPartialBytes);
  }
  static volatile uint64_t sink;
  sink = checksum;  // keeps the reads observable
  return 0;
}
