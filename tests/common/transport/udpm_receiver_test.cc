#include "common/transport/udpm_receiver.h"

#include <arpa/inet.h>

#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

void Put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
void Put16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v >> 8));
  out.push_back(static_cast<uint8_t>(v));
}

/// A short ("LC02") datagram as LCM 1.3 sends one: magic, seqno, channel and its NUL, data.
std::vector<uint8_t> Short(const std::string& channel, const std::string& data, uint32_t seqno = 7) {
  std::vector<uint8_t> out;
  Put32(out, 0x4c433032);
  Put32(out, seqno);
  out.insert(out.end(), channel.begin(), channel.end());
  out.push_back(0);
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

/// The fragments ("LC03") LCM 1.3 sends for `data` on `channel`, `piece` bytes each (the
/// first carries the channel and its NUL within the piece, as LCM's does).
std::vector<std::vector<uint8_t>> Fragments(const std::string& channel, const std::string& data,
                                            uint32_t seqno, size_t piece = 100) {
  const size_t first = piece - channel.size() - 1;
  const size_t rest = data.size() > first ? data.size() - first : 0;
  const uint16_t count = static_cast<uint16_t>(1 + (rest + piece - 1) / piece);
  std::vector<std::vector<uint8_t>> out;
  size_t offset = 0;
  for (uint16_t k = 0; k < count; ++k) {
    std::vector<uint8_t> d;
    Put32(d, 0x4c433033);
    Put32(d, seqno);
    Put32(d, static_cast<uint32_t>(data.size()));
    Put32(d, static_cast<uint32_t>(offset));
    Put16(d, k);
    Put16(d, count);
    size_t n = piece;
    if (k == 0) {
      d.insert(d.end(), channel.begin(), channel.end());
      d.push_back(0);
      n = first;
    }
    n = std::min(n, data.size() - offset);
    d.insert(d.end(), data.begin() + static_cast<long>(offset), data.begin() + static_cast<long>(offset + n));
    offset += n;
    out.push_back(std::move(d));
  }
  return out;
}

sockaddr_in From(uint16_t port, uint32_t host = 0x7f000001) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(host);
  a.sin_port = htons(port);
  return a;
}

/// Collects what a reassembler delivers.
struct Sink {
  std::vector<std::pair<std::string, std::string>> got;
  UdpmWanted wanted = [](const char* channel) { return std::strcmp(channel, "UNWANTED") != 0; };
  UdpmDeliver deliver = [this](const UdpmMessage& m) {
    got.emplace_back(m.channel, std::string(reinterpret_cast<const char*>(m.data), m.size));
  };
};

std::string Bytes(size_t n, int seed) {
  std::string s(n, '\0');
  for (size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 131 + static_cast<size_t>(seed) * 7) & 0xff);
  return s;
}

}  // namespace

TEST_CASE("a short datagram is delivered with its channel and bytes", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  const auto d = Short("SGAD_OBS_a", std::string("\x01\x00\x02", 3));
  r.Add(From(1), d.data(), d.size(), 123, sink.wanted, sink.deliver);
  REQUIRE(sink.got.size() == 1);
  CHECK(sink.got[0].first == "SGAD_OBS_a");
  CHECK(sink.got[0].second == std::string("\x01\x00\x02", 3));
  // An empty payload is a message too; an unwanted channel is not delivered.
  const auto empty = Short("X", "");
  r.Add(From(1), empty.data(), empty.size(), 0, sink.wanted, sink.deliver);
  const auto unwanted = Short("UNWANTED", "abc");
  r.Add(From(1), unwanted.data(), unwanted.size(), 0, sink.wanted, sink.deliver);
  REQUIRE(sink.got.size() == 2);
  CHECK(sink.got[1].second.empty());
  CHECK(r.drops().total() == 0);
}

TEST_CASE("malformed datagrams are counted and never delivered", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  std::vector<std::vector<uint8_t>> bad;
  bad.push_back({});                                 // empty
  bad.push_back({0x4c, 0x43, 0x30});                 // shorter than a header
  auto d = Short("CH", "x");
  d[3] = '9';                                        // bad magic
  bad.push_back(d);
  d = Short("CH", "");
  d.pop_back();                                      // channel without its NUL
  bad.push_back(d);
  bad.push_back(Short(std::string(64, 'c'), "x"));   // channel longer than LCM's 63
  for (const auto& b : bad) r.Add(From(1), b.data(), b.size(), 0, sink.wanted, sink.deliver);
  CHECK(sink.got.empty());
  CHECK(r.drops().malformed == static_cast<int64_t>(bad.size()));
  // 63 characters is the longest accepted; an empty name is accepted (as LCM does).
  const auto longest = Short(std::string(63, 'c'), "x");
  r.Add(From(1), longest.data(), longest.size(), 0, sink.wanted, sink.deliver);
  const auto unnamed = Short("", "data");
  r.Add(From(1), unnamed.data(), unnamed.size(), 0, sink.wanted, sink.deliver);
  CHECK(sink.got.size() == 2);
}

TEST_CASE("fragments are put together in any order, per sender", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  const std::string a = Bytes(1000, 1), b = Bytes(777, 2);
  auto fa = Fragments("SGAD_BIG", a, 5);
  auto fb = Fragments("SGAD_BIG", b, 5);  // the same seqno from another sender
  REQUIRE(fa.size() == 11);
  // Interleaved senders; sender b's later fragments reversed (its first still first: LCM
  // keeps no fragment that arrives before the message's first).
  for (size_t k = 0; k < fb.size(); ++k) {
    if (k < fa.size()) r.Add(From(1), fa[k].data(), fa[k].size(), 0, sink.wanted, sink.deliver);
    const size_t j = k == 0 ? 0 : fb.size() - k;
    r.Add(From(2), fb[j].data(), fb[j].size(), 0, sink.wanted, sink.deliver);
  }
  CHECK(sink.got.size() == 1);  // b complete, a still missing fragments
  for (size_t k = fb.size(); k < fa.size(); ++k) {
    r.Add(From(1), fa[k].data(), fa[k].size(), 0, sink.wanted, sink.deliver);
  }
  REQUIRE(sink.got.size() == 2);
  CHECK(sink.got[0] == std::make_pair(std::string("SGAD_BIG"), b));
  CHECK(sink.got[1] == std::make_pair(std::string("SGAD_BIG"), a));
  CHECK(r.partial_messages() == 0);
  CHECK(r.partial_bytes() == 0);
  CHECK(r.drops().total() == 0);
}

TEST_CASE("a repeated or out-of-bounds fragment abandons its message", "[udpm]") {
  Sink sink;
  const std::string data = Bytes(500, 3);
  SECTION("repeated") {
    UdpmReassembler r;
    auto f = Fragments("CH", data, 9);
    r.Add(From(1), f[0].data(), f[0].size(), 0, sink.wanted, sink.deliver);
    r.Add(From(1), f[1].data(), f[1].size(), 0, sink.wanted, sink.deliver);
    r.Add(From(1), f[1].data(), f[1].size(), 0, sink.wanted, sink.deliver);  // again
    for (size_t k = 2; k < f.size(); ++k) r.Add(From(1), f[k].data(), f[k].size(), 0, sink.wanted, sink.deliver);
    CHECK(sink.got.empty());
    CHECK(r.drops().malformed == 1);
    CHECK(r.partial_messages() == 0);
  }
  SECTION("offset past the end") {
    UdpmReassembler r;
    auto f = Fragments("CH", data, 9);
    f[2][12] = 0x7f;  // fragment_offset's top byte
    for (const auto& d : f) r.Add(From(1), d.data(), d.size(), 0, sink.wanted, sink.deliver);
    CHECK(sink.got.empty());
    CHECK(r.partial_messages() == 0);
    CHECK(r.partial_bytes() == 0);
  }
  SECTION("fragment number out of range, or no fragments") {
    UdpmReassembler r;
    auto f = Fragments("CH", data, 9);
    f[1][17] = static_cast<uint8_t>(f.size());  // fragment_no == fragments_in_msg
    r.Add(From(1), f[1].data(), f[1].size(), 0, sink.wanted, sink.deliver);
    auto g = Fragments("CH", data, 10);
    g[0][18] = 0;
    g[0][19] = 0;
    r.Add(From(1), g[0].data(), g[0].size(), 0, sink.wanted, sink.deliver);
    CHECK(r.drops().malformed == 2);
    CHECK(r.partial_messages() == 0);
  }
}

TEST_CASE("a newer message from a sender abandons its incomplete one", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  const auto old_msg = Fragments("CH", Bytes(300, 4), 1);
  const auto new_msg = Fragments("CH", Bytes(300, 5), 2);
  r.Add(From(1), old_msg[0].data(), old_msg[0].size(), 0, sink.wanted, sink.deliver);
  for (const auto& d : new_msg) r.Add(From(1), d.data(), d.size(), 0, sink.wanted, sink.deliver);
  // The old message's late fragments are not delivered as anything.
  for (size_t k = 1; k < old_msg.size(); ++k) {
    r.Add(From(1), old_msg[k].data(), old_msg[k].size(), 0, sink.wanted, sink.deliver);
  }
  REQUIRE(sink.got.size() == 1);
  CHECK(sink.got[0].second == Bytes(300, 5));
  CHECK(r.drops().incomplete == 1);
  CHECK(r.drops().malformed == 0);
}

TEST_CASE("fragments that overlap and leave a hole are not delivered", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  auto f = Fragments("CH", Bytes(500, 6), 4);  // pieces at 0 (97 bytes), 97, 197, 297, 397, 497
  REQUIRE(f.size() == 6);
  // Fragment 2 claims offset 150 instead of 197: bytes 150..196 twice, 250..296 never.
  f[2][14] = 0;
  f[2][15] = 150;
  for (const auto& d : f) r.Add(From(1), d.data(), d.size(), 0, sink.wanted, sink.deliver);
  CHECK(sink.got.empty());
  CHECK(r.drops().malformed == 1);
  CHECK(r.partial_messages() == 0);
  CHECK(r.partial_bytes() == 0);
}

TEST_CASE("what fragments hold is bounded in messages and bytes", "[udpm]") {
  UdpmReassembler r;
  Sink sink;
  // Only first fragments, from more senders than are kept.
  const int senders = static_cast<int>(kUdpmMaxPartialMessages) + 10;
  for (int s = 0; s < senders; ++s) {
    const auto f = Fragments("CH", Bytes(5000, s), 1);
    r.Add(From(static_cast<uint16_t>(1000 + s)), f[0].data(), f[0].size(), 0, sink.wanted, sink.deliver);
  }
  CHECK(r.partial_messages() == kUdpmMaxPartialMessages);
  CHECK(r.drops().incomplete == 10);
  // Claimed sizes: one message over the limit is refused; large ones evict to fit.
  UdpmReassembler big;
  std::vector<uint8_t> d;
  Put32(d, 0x4c433033);
  Put32(d, 1);
  Put32(d, static_cast<uint32_t>(kUdpmMaxMessageBytes + 1));
  Put32(d, 0);
  Put16(d, 0);
  Put16(d, 2);
  d.push_back('C');
  d.push_back(0);
  big.Add(From(1), d.data(), d.size(), 0, sink.wanted, sink.deliver);
  CHECK(big.drops().too_large == 1);
  CHECK(big.partial_messages() == 0);
  for (int s = 0; s < 10; ++s) {
    std::vector<uint8_t> e = d;
    const uint32_t largest = static_cast<uint32_t>(kUdpmMaxMessageBytes);  // the largest allowed
    for (int i = 0; i < 4; ++i) e[static_cast<size_t>(8 + i)] = static_cast<uint8_t>(largest >> (24 - 8 * i));
    big.Add(From(static_cast<uint16_t>(10 + s)), e.data(), e.size(), 0, sink.wanted, sink.deliver);
    CHECK(big.partial_bytes() <= kUdpmMaxPartialBytes);
  }
  // Four would fill the 16 MiB exactly, and their fragment records are counted too.
  CHECK(big.partial_messages() == kUdpmMaxPartialBytes / kUdpmMaxMessageBytes - 1);
  // More fragments than bytes is not LCM's (each carries a byte at least).
  UdpmReassembler many;
  std::vector<uint8_t> m = d;
  m[8] = m[9] = m[10] = 0;
  m[11] = 100;  // 100 bytes
  m[18] = 0;
  m[19] = 101;  // in 101 fragments
  many.Add(From(1), m.data(), m.size(), 0, sink.wanted, sink.deliver);
  CHECK(many.drops().malformed == 1);
  CHECK(many.partial_messages() == 0);
  // An unwanted channel's fragments are not kept at all.
  UdpmReassembler none;
  const auto u = Fragments("UNWANTED", Bytes(500, 1), 3);
  for (const auto& f : u) none.Add(From(1), f.data(), f.size(), 0, sink.wanted, sink.deliver);
  CHECK(none.partial_messages() == 0);
}

TEST_CASE("udpm URLs parse as LCM reads them, and bad ones are named", "[udpm]") {
  const UdpmAddress a = ParseUdpmUrl("udpm://239.255.76.67:7667?ttl=0");
  CHECK(ntohl(a.group.s_addr) == 0xefff4c43u);
  CHECK(a.port == 7667);
  CHECK(a.recv_buf_size == 0);
  CHECK(a.ttl == 0);
  const UdpmAddress b = ParseUdpmUrl("udpm://239.1.2.3:9000?ttl=1&recv_buf_size=2097152");
  CHECK(b.port == 9000);
  CHECK(b.ttl == 1);
  CHECK(b.recv_buf_size == 2097152);
  CHECK(ParseUdpmUrl("udpm://").port == 7667);  // LCM's default group and port
  CHECK_THROWS_WITH(ParseUdpmUrl("memq://"), Catch::Contains("not a udpm:// URL"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://10.0.0.1:7667"), Catch::Contains("not a multicast group"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://239.x.0.1:7667"), Catch::Contains("not an IPv4 address"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://239.0.0.1:70000"), Catch::Contains("not a port"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://239.0.0.1:7667?ttl=300"), Catch::Contains("ttl '300'"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://239.0.0.1:7667?recv_buf_size=big"), Catch::Contains("recv_buf_size 'big'"));
  CHECK_THROWS_WITH(ParseUdpmUrl("udpm://239.0.0.1:7667?tll=1"), Catch::Contains("unknown option 'tll'"));
}

}  // namespace sgad
