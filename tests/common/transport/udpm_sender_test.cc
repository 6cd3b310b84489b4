// The direct udpm sender without a network: what fits one datagram, and what is refused
// before anything is sent. Sending itself is tested over udpm in a private network
// namespace (transport_test's "[.udpm]" cases, run by udpm_netns_test).

#include "common/transport/udpm_sender.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "common/transport/udpm_receiver.h"

namespace sgad {
namespace {

TEST_CASE("a message fits one udpm datagram as LCM's short messages do", "[udpm]") {
  const std::string channel = "SGAD_ACTION_sim0";
  // LCM 1.3 on Linux: channel + NUL + payload of at most 65499 bytes is one datagram.
  CHECK(UdpmSender::FitsOneDatagram(channel, kUdpmShortMessageMax - channel.size() - 1));
  CHECK_FALSE(UdpmSender::FitsOneDatagram(channel, kUdpmShortMessageMax - channel.size()));
  CHECK(UdpmSender::FitsOneDatagram("", 0));
  CHECK(UdpmSender::FitsOneDatagram(std::string(kUdpmMaxChannel, 'c'), 10));
  CHECK_FALSE(UdpmSender::FitsOneDatagram(std::string(kUdpmMaxChannel + 1, 'c'), 10));  // LCM refuses it
  CHECK_FALSE(UdpmSender::FitsOneDatagram(std::string("A\0B", 3), 10));
}

TEST_CASE("a direct sender refuses a bad URL and a batch with a message too large, sending nothing",
          "[udpm]") {
  CHECK_THROWS_WITH(UdpmSender("memq://"), Catch::Contains("not a udpm:// URL"));
  CHECK_THROWS_WITH(UdpmSender("udpm://10.0.0.1:7667"), Catch::Contains("not a multicast group"));
  // Opening the socket sends nothing; the batch is checked whole before the first send.
  UdpmSender sender("udpm://239.255.76.67:7667?ttl=0");
  const std::string small = "SMALL";
  const std::string big = "BIG";
  const std::vector<uint8_t> bytes(kUdpmShortMessageMax, 1);
  const UdpmOutgoing batch[2] = {{&small, bytes.data(), 10}, {&big, bytes.data(), bytes.size()}};
  CHECK_THROWS_WITH(sender.Send(batch, 2), Catch::Contains("message 1 of the batch does not fit one datagram"));
  const UdpmOutgoing no_channel[1] = {{nullptr, bytes.data(), 10}};
  CHECK_THROWS_WITH(sender.Send(no_channel, 1), Catch::Contains("message 0 of the batch"));
  CHECK(sender.sent() == 0);
  CHECK(sender.last_error().empty());
  CHECK(sender.Send(batch, 0) == 0);
}

}  // namespace
}  // namespace sgad
