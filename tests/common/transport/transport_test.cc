#include "common/transport/transport.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "common/transport/udpm_receiver.h"
#include "sgad/ping_t.hpp"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

LcmConfig Memq(int queue_capacity = 256) {
  LcmConfig config;
  config.url = "memq://";
  config.queue_capacity = queue_capacity;
  return config;
}

sgad::ping_t MakePing(int64_t seq) {
  sgad::ping_t p;
  p.utime = NowUtime();
  p.seq = seq;
  p.sender = "test";
  p.reply_utime = 0;
  p.payload_size = 3;
  p.payload = {1, 2, 3};
  return p;
}

/// Sets an environment variable for the lifetime of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    if (old) old_ = old;
    had_ = old != nullptr;
    if (value) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace

TEST_CASE("typed publish and subscribe round-trip over memq", "[transport]") {
  Transport t(Memq());
  std::vector<sgad::ping_t> got;
  const SubscriptionId id = t.Subscribe<sgad::ping_t>(
      "SGAD_TEST", [&](const sgad::ping_t& m, const MessageInfo& info) {
        CHECK(info.channel == "SGAD_TEST");
        CHECK(info.size == static_cast<size_t>(m.getEncodedSize()));
        got.push_back(m);
      });
  for (int i = 0; i < 5; ++i) REQUIRE(t.Publish("SGAD_TEST", MakePing(i)));
  int handled = 0;
  while (handled < 5 && t.Handle(std::chrono::milliseconds(100)) > 0) handled = got.size();
  REQUIRE(got.size() == 5);
  for (int i = 0; i < 5; ++i) CHECK(got[i].seq == i);
  CHECK(got[4].payload == std::vector<uint8_t>{1, 2, 3});
  CHECK(t.stats(id).received == 5);
  CHECK(t.stats(id).decode_errors == 0);
}

TEST_CASE("undecodable bytes are counted, never delivered", "[transport]") {
  Transport t(Memq());
  int delivered = 0;
  const SubscriptionId id = t.Subscribe<sgad::ping_t>(
      "SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++delivered; });
  const uint8_t garbage[] = {0xde, 0xad, 0xbe, 0xef, 0x01};
  t.PublishRaw("SGAD_TEST", garbage, sizeof(garbage));
  // A valid message followed by extra bytes is rejected too.
  const sgad::ping_t p = MakePing(1);
  std::vector<uint8_t> bytes(p.getEncodedSize() + 4, 0);
  p.encode(bytes.data(), 0, p.getEncodedSize());
  t.PublishRaw("SGAD_TEST", bytes.data(), bytes.size());
  t.Publish("SGAD_TEST", p);
  while (t.Handle(std::chrono::milliseconds(50)) > 0) {
  }
  const SubscriptionStats s = t.stats(id);
  CHECK(s.received == 3);
  CHECK(s.decode_errors == 2);
  CHECK(delivered == 1);
  CHECK_THAT(s.last_error, Catch::Contains("trailing bytes"));
}

TEST_CASE("a throwing handler surfaces after dispatch, and handling resumes", "[transport]") {
  Transport t(Memq());
  int calls = 0;
  const SubscriptionId id = t.Subscribe<sgad::ping_t>(
      "SGAD_TEST", [&](const sgad::ping_t& m, const MessageInfo&) {
        ++calls;
        if (m.seq == 0) throw std::runtime_error("boom");
      });
  t.Publish("SGAD_TEST", MakePing(0));
  t.Publish("SGAD_TEST", MakePing(1));
  CHECK_THROWS_WITH(t.Handle(std::chrono::milliseconds(100)),
                    Catch::Contains("SGAD_TEST") && Catch::Contains("boom"));
  CHECK(calls == 1);
  CHECK(t.Handle(std::chrono::milliseconds(100)) == 1);
  CHECK(calls == 2);
  CHECK(t.stats(id).handler_errors == 1);
}

TEST_CASE("Handle times out with nothing to do", "[transport]") {
  Transport t(Memq());
  t.Subscribe<sgad::ping_t>("SGAD_TEST", [](const sgad::ping_t&, const MessageInfo&) {});
  const auto start = std::chrono::steady_clock::now();
  CHECK(t.Handle(std::chrono::milliseconds(30)) == 0);
  CHECK(std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(25));
}

// memq delivers straight to handlers, so queue capacities only act on real sockets. This
// test is hidden; the netns integration test runs it inside a private network namespace
// with LCM_DEFAULT_URL set to a udpm URL.
TEST_CASE("the queue capacity bounds what a slow subscriber keeps", "[.udpm]") {
  const char* url = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(url != nullptr);
  REQUIRE(std::string(url).rfind("udpm://", 0) == 0);
  Transport t(LcmConfig{});
  int small = 0;
  int large = 0;
  SubscribeOptions options;
  options.queue_capacity = 10;
  t.Subscribe<sgad::ping_t>(
      "SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++small; }, options);
  t.Subscribe<sgad::ping_t>("SGAD_TEST",
                            [&](const sgad::ping_t&, const MessageInfo&) { ++large; });
  for (int i = 0; i < 100; ++i) t.Publish("SGAD_TEST", MakePing(i));
  // Let LCM's receive thread queue everything before the first Handle().
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  while (t.Handle(std::chrono::milliseconds(200)) > 0) {
  }
  // udpm keeps up to the capacity queued, plus the one message its receive thread holds.
  CHECK(small >= 10);
  CHECK(small <= 11);
  CHECK(large == 100);
}

// Hidden like the test above (a real socket per lane); run by the netns integration test.
TEST_CASE("publish lanes send from several threads at once, and every message arrives", "[.udpm]") {
  const char* url = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(url != nullptr);
  REQUIRE(std::string(url).rfind("udpm://", 0) == 0);
  LcmConfig config;
  config.publish_lanes = 3;
  Transport sender(config);
  REQUIRE(sender.publish_lanes() == 3);
  constexpr int kThreads = 3;
  // Assertions stay on this thread (Catch is not thread-safe): the threads count refusals.
  const auto blast = [&](int each, int64_t first_seq) {
    std::atomic<int> refused{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        for (int i = 0; i < each; ++i) {
          if (!sender.Publish("SGAD_LANES", MakePing(first_seq + t * each + i))) ++refused;
        }
      });
    }
    for (std::thread& t : threads) t.join();
    return refused.load();
  };
  // Under contention every lane sends (nobody listens yet, so no receive buffer fills).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::vector<int64_t> sends = sender.lane_sends();
  while ((sends[1] == 0 || sends[2] == 0) && std::chrono::steady_clock::now() < deadline) {
    CHECK(blast(200, 100000) == 0);
    sends = sender.lane_sends();
  }
  REQUIRE(sends.size() == 3);
  CHECK(sends[1] > 0);
  CHECK(sends[2] > 0);
  // What the lanes send arrives: a burst the receive buffer holds, from three threads. The
  // receiver opens only now, so none of the contention phase fills its socket's buffer.
  Transport receiver(LcmConfig{});
  CHECK(receiver.publish_lanes() == 1);
  std::set<int64_t> got;
  receiver.Subscribe<sgad::ping_t>("SGAD_LANES", [&](const sgad::ping_t& m, const MessageInfo&) {
    got.insert(m.seq);
  },
                                   SubscribeOptions{4096, false});
  const std::vector<int64_t> before = sender.lane_sends();
  constexpr int kEach = 40;
  CHECK(blast(kEach, 0) == 0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (static_cast<int>(got.size()) < kThreads * kEach && std::chrono::steady_clock::now() < until) {
    receiver.Handle(std::chrono::milliseconds(20));
  }
  CHECK(static_cast<int>(got.size()) == kThreads * kEach);
  const std::vector<int64_t> after = sender.lane_sends();
  CHECK(after[0] + after[1] + after[2] - before[0] - before[1] - before[2] == kThreads * kEach);
  CHECK(sender.publish_errors() == 0);
}

// Hidden like the tests above (two multicast ports); run by the netns integration test.
TEST_CASE("with publish_url, each side hears only the other's traffic", "[.udpm]") {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(env != nullptr);
  const std::string url_a = env;
  REQUIRE(url_a.rfind("udpm://", 0) == 0);
  // The same group on the next port.
  const size_t query = url_a.find('?');
  const size_t colon = url_a.rfind(':', query);
  REQUIRE(colon != std::string::npos);
  const int port = UdpmPort(url_a);
  REQUIRE(port > 0);
  const std::string url_b = url_a.substr(0, colon + 1) + std::to_string(port + 1) +
                            (query == std::string::npos ? "" : url_a.substr(query));
  LcmConfig service_config, client_config;
  service_config.url = url_a;
  service_config.publish_url = url_b;
  client_config.url = url_b;
  client_config.publish_url = url_a;
  Transport service(service_config), client(client_config);
  CHECK(service.url() == url_a);
  CHECK(service.publish_url() == url_b);
  CHECK(client.publish_url() == url_a);
  CHECK(service.publish_lanes() == 1);
  // Each side subscribes to both channels; it must get only the other side's.
  std::vector<int64_t> service_got, client_got;
  for (const char* channel : {"SGAD_UP", "SGAD_DOWN"}) {
    service.Subscribe<sgad::ping_t>(channel, [&](const sgad::ping_t& m, const MessageInfo&) {
      service_got.push_back(m.seq);
    });
    client.Subscribe<sgad::ping_t>(channel, [&](const sgad::ping_t& m, const MessageInfo&) {
      client_got.push_back(m.seq);
    });
  }
  constexpr int kEach = 20;
  for (int i = 0; i < kEach; ++i) {
    REQUIRE(client.Publish("SGAD_UP", MakePing(i)));
    REQUIRE(service.Publish("SGAD_DOWN", MakePing(1000 + i)));
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((service_got.size() < kEach || client_got.size() < kEach) &&
         std::chrono::steady_clock::now() < until) {
    service.Handle(std::chrono::milliseconds(5));
    client.Handle(std::chrono::milliseconds(5));
  }
  // A little longer: anything looped back to its own sender would arrive by now.
  for (int i = 0; i < 10; ++i) {
    service.Handle(std::chrono::milliseconds(5));
    client.Handle(std::chrono::milliseconds(5));
  }
  REQUIRE(service_got.size() == kEach);
  REQUIRE(client_got.size() == kEach);
  for (int i = 0; i < kEach; ++i) {
    CHECK(service_got[static_cast<size_t>(i)] == i);
    CHECK(client_got[static_cast<size_t>(i)] == 1000 + i);
  }
  CHECK(service.lane_sends() == std::vector<int64_t>{kEach});
}

// Hidden (real sockets); run by the netns integration test.
TEST_CASE("direct receive hears LCM's senders, fragmented messages and patterns, in order", "[.udpm]") {
  const char* url = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(url != nullptr);
  LcmConfig direct_config;
  direct_config.receive = "direct";
  Transport lcm_side(LcmConfig{}), direct(direct_config);
  std::vector<std::pair<int, int64_t>> got;  // (subscription, seq)
  std::vector<size_t> sizes;
  direct.Subscribe<sgad::ping_t>("SGAD_DIRECT_T", [&](const sgad::ping_t& m, const MessageInfo& info) {
    got.emplace_back(0, m.seq);
    sizes.push_back(m.payload.size());
    CHECK(info.channel == "SGAD_DIRECT_T");
    CHECK(info.recv_utime > 0);
  });
  SubscribeOptions regex;
  regex.regex = true;
  const SubscriptionId pattern = direct.Subscribe<sgad::ping_t>(
      "SGAD_DIR.*", [&](const sgad::ping_t& m, const MessageInfo&) { got.emplace_back(1, m.seq); }, regex);
  int lcm_got = 0;
  lcm_side.Subscribe<sgad::ping_t>("SGAD_DIRECT_BACK", [&](const sgad::ping_t&, const MessageInfo&) { ++lcm_got; });
  // Small messages, and large ones LCM sends in fragments (over 65499 bytes on Linux).
  constexpr int kEach = 30;
  for (int i = 0; i < kEach; ++i) {
    sgad::ping_t p = MakePing(i);
    if (i % 3 == 2) {
      p.payload_size = 65536 - i;  // ping_t's cap
      p.payload.assign(static_cast<size_t>(p.payload_size), static_cast<uint8_t>(i));
    }
    REQUIRE(lcm_side.Publish("SGAD_NOT_SUBSCRIBED", MakePing(i)));  // small: see below
    REQUIRE(lcm_side.Publish("SGAD_DIRECT_T", p));
    // The kernel's socket buffer is the only queue (208 KB by default, and a large message
    // is two 65 KB datagrams): read as they come.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (got.size() < static_cast<size_t>(2 * (i + 1)) && std::chrono::steady_clock::now() < until) {
      direct.Handle(std::chrono::milliseconds(5), 64);
    }
  }
  // The LCM side's own socket also took the large messages above (its receive thread drops
  // unsubscribed ones, but on a loaded machine its buffer may still be full for a moment):
  // sent again until heard.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (lcm_got < 1 && std::chrono::steady_clock::now() < until) {
    REQUIRE(direct.Publish("SGAD_DIRECT_BACK", MakePing(0)));
    lcm_side.Handle(std::chrono::milliseconds(50));
  }
  REQUIRE(got.size() == 2 * kEach);
  CHECK(lcm_got >= 1);
  for (int i = 0; i < kEach; ++i) {
    // Each message goes to both subscriptions, in the order they were made.
    CHECK(got[static_cast<size_t>(2 * i)] == std::make_pair(0, int64_t{i}));
    CHECK(got[static_cast<size_t>(2 * i + 1)] == std::make_pair(1, int64_t{i}));
    CHECK(sizes[static_cast<size_t>(i)] == (i % 3 == 2 ? static_cast<size_t>(65536 - i) : 3u));
  }
  // After unsubscribing, only the plain subscription hears.
  direct.Unsubscribe(pattern);
  got.clear();
  REQUIRE(lcm_side.Publish("SGAD_DIRECT_T", MakePing(99)));
  const auto until2 = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.empty() && std::chrono::steady_clock::now() < until2) direct.Handle(std::chrono::milliseconds(5));
  for (int i = 0; i < 5; ++i) direct.Handle(std::chrono::milliseconds(5));
  REQUIRE(got.size() == 1);
  CHECK(got[0] == std::make_pair(0, int64_t{99}));
  CHECK(direct.stats(1).decode_errors == 0);
  // A handler that calls Handle again is refused (its read's buffers are in use), and
  // surfaces as a handler error; handling goes on.
  direct.Subscribe<sgad::ping_t>("SGAD_DIRECT_NEST", [&](const sgad::ping_t&, const MessageInfo&) {
    direct.Handle(std::chrono::milliseconds(0));
  });
  REQUIRE(lcm_side.Publish("SGAD_DIRECT_NEST", MakePing(1)));
  bool refused = false;
  const auto until3 = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!refused && std::chrono::steady_clock::now() < until3) {
    try {
      direct.Handle(std::chrono::milliseconds(5));
    } catch (const HandlerError& e) {
      CHECK_THAT(e.what(), Catch::Contains("called from inside a message handler"));
      refused = true;
    }
  }
  CHECK(refused);
}

// Hidden (multicast); run by the netns integration test.
TEST_CASE("direct send: a batch reaches LCM's and direct receivers in order, large messages through LCM",
          "[.udpm]") {
  const char* url = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(url != nullptr);
  LcmConfig send_config;
  send_config.send = "direct";
  Transport sender(send_config);
  REQUIRE(sender.sends_direct());
  LcmConfig direct_config;
  direct_config.receive = "direct";
  Transport lcm_side(LcmConfig{}), direct(direct_config);
  std::vector<int64_t> by_lcm, by_direct;
  lcm_side.Subscribe<sgad::ping_t>(
      "SGAD_DSEND", [&](const sgad::ping_t& m, const MessageInfo&) { by_lcm.push_back(m.seq); },
      SubscribeOptions{4096, false});
  direct.Subscribe<sgad::ping_t>("SGAD_DSEND",
                                 [&](const sgad::ping_t& m, const MessageInfo&) { by_direct.push_back(m.seq); });
  const auto collect = [&](size_t want) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while ((by_lcm.size() < want || by_direct.size() < want) && std::chrono::steady_clock::now() < until) {
      lcm_side.Handle(std::chrono::milliseconds(1));
      direct.Handle(std::chrono::milliseconds(1), 64);
    }
  };
  // 70 small messages: two system calls (64 and 6), read in the order sent. The direct
  // receiver's socket buffer (the kernel's default) holds them all until it reads.
  std::vector<OutgoingMessage> batch;
  for (int i = 0; i < 70; ++i) batch.push_back(Transport::Encode("SGAD_DSEND", MakePing(i)));
  REQUIRE(sender.PublishBatch(batch) == 70);
  collect(70);
  std::vector<int64_t> expected(70);
  for (int i = 0; i < 70; ++i) expected[static_cast<size_t>(i)] = i;
  CHECK(by_lcm == expected);
  CHECK(by_direct == expected);
  // One message larger than a datagram, between two small ones: it goes through LCM's
  // fragments (another socket, so only the set is certain), the others directly.
  by_lcm.clear();
  by_direct.clear();
  batch.clear();
  batch.push_back(Transport::Encode("SGAD_DSEND", MakePing(100)));
  sgad::ping_t large = MakePing(101);
  large.payload_size = 65536;
  large.payload.assign(65536, 7);
  batch.push_back(Transport::Encode("SGAD_DSEND", large));
  REQUIRE_FALSE(batch.back().bytes.size() < 65499);
  batch.push_back(Transport::Encode("SGAD_DSEND", MakePing(102)));
  REQUIRE(sender.PublishBatch(batch) == 3);
  collect(3);
  CHECK(std::set<int64_t>(by_lcm.begin(), by_lcm.end()) == std::set<int64_t>{100, 101, 102});
  CHECK(std::set<int64_t>(by_direct.begin(), by_direct.end()) == std::set<int64_t>{100, 101, 102});
  // A single Publish goes directly too; every send counts on the one lane.
  REQUIRE(sender.Publish("SGAD_DSEND", MakePing(200)));
  collect(4);
  CHECK(by_direct.back() == 200);
  CHECK(sender.lane_sends() == std::vector<int64_t>{74});
  CHECK(sender.publish_errors() == 0);
  CHECK(direct.stats(1).decode_errors == 0);
  // Direct send sends on one socket: more publish lanes are refused, naming both settings.
  send_config.publish_lanes = 2;
  CHECK_THROWS_WITH(Transport(send_config), Catch::Contains("lcm.send 'direct'") &&
                                                Catch::Contains("publish_lanes must be 1"));
}

TEST_CASE("direct send writes LCM's short messages, numbered one after another", "[.udpm]") {
  const char* url = std::getenv("LCM_DEFAULT_URL");
  REQUIRE(url != nullptr);
  const UdpmAddress address = ParseUdpmUrl(url);
  // A plain socket in the group sees the datagrams as they are on the wire.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  REQUIRE(fd >= 0);
  const int one = 1;
  REQUIRE(::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) == 0);
  sockaddr_in bind_addr{};
  bind_addr.sin_family = AF_INET;
  bind_addr.sin_port = htons(address.port);
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&bind_addr), sizeof(bind_addr)) == 0);
  ip_mreq membership{};
  membership.imr_multiaddr = address.group;
  REQUIRE(::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &membership, sizeof(membership)) == 0);
  timeval timeout{2, 0};
  REQUIRE(::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout)) == 0);

  LcmConfig send_config;
  send_config.send = "direct";
  Transport sender(send_config);
  std::vector<OutgoingMessage> batch;
  for (int i = 0; i < 3; ++i) batch.push_back(Transport::Encode("SGAD_WIRE", MakePing(i)));
  REQUIRE(sender.PublishBatch(batch) == 3);
  REQUIRE(sender.Publish("SGAD_WIRE", MakePing(3)));
  std::vector<uint32_t> seqnos;
  std::vector<uint8_t> buf(65536);
  const std::string channel = "SGAD_WIRE";
  for (int i = 0; i < 4;) {
    const ssize_t got = ::recv(fd, buf.data(), buf.size(), 0);
    REQUIRE(got > 0);
    // LCM's own self-test message (its receive side checks itself when it opens) is not ours.
    if (static_cast<size_t>(got) < 8 + channel.size() + 1 ||
        std::memcmp(buf.data() + 8, channel.c_str(), channel.size() + 1) != 0) {
      continue;
    }
    const std::vector<uint8_t>& payload = batch[static_cast<size_t>(std::min(i, 2))].bytes;
    REQUIRE(static_cast<size_t>(got) == 8 + channel.size() + 1 + payload.size());
    CHECK(std::memcmp(buf.data(), "LC02", 4) == 0);
    seqnos.push_back((uint32_t{buf[4]} << 24) | (uint32_t{buf[5]} << 16) | (uint32_t{buf[6]} << 8) | buf[7]);
    CHECK(std::memcmp(buf.data() + 8, channel.c_str(), channel.size() + 1) == 0);  // with its NUL
    sgad::ping_t m;
    REQUIRE(m.decode(buf.data() + 8 + channel.size() + 1, 0, static_cast<int>(payload.size())) ==
            static_cast<int>(payload.size()));
    CHECK(m.seq == i);
    ++i;
  }
  ::close(fd);
  CHECK(seqnos == std::vector<uint32_t>{0, 1, 2, 3});
}

TEST_CASE("direct send with a key: every message of a batch carries its own trailer", "[.udpm]") {
  const std::string key_path = testing::TestTempPath("transport_test", "direct.key").string();
  std::remove(key_path.c_str());
  WriteAuthKeyFile(key_path, false);
  LcmConfig send_config;
  send_config.send = "direct";
  send_config.key_file = key_path;
  Transport sender(send_config);
  LcmConfig receive_config;
  receive_config.receive = "direct";
  receive_config.key_file = key_path;
  Transport receiver(receive_config);
  std::vector<int64_t> got;
  const SubscriptionId id = receiver.Subscribe<sgad::ping_t>(
      "SGAD_DSEND_KEY", [&](const sgad::ping_t& m, const MessageInfo&) { got.push_back(m.seq); });
  std::vector<OutgoingMessage> batch;
  for (int i = 0; i < 10; ++i) batch.push_back(Transport::Encode("SGAD_DSEND_KEY", MakePing(i)));
  REQUIRE(sender.PublishBatch(batch) == 10);
  REQUIRE(sender.PublishBatch(batch) == 10);  // the same bytes again: sealed anew, not replays
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got.size() < 20 && std::chrono::steady_clock::now() < until) receiver.Handle(std::chrono::milliseconds(5));
  REQUIRE(got.size() == 20);
  for (int i = 0; i < 20; ++i) CHECK(got[static_cast<size_t>(i)] == i % 10);
  CHECK(receiver.stats(id).auth.total() == 0);
}

TEST_CASE("a handler may unsubscribe itself and others, which are not called again", "[transport]") {
  Transport t(Memq());
  int first = 0, second = 0, third = 0;
  SubscriptionId id1 = 0, id2 = 0;
  id1 = t.Subscribe<sgad::ping_t>("SGAD_UNSUB", [&](const sgad::ping_t&, const MessageInfo&) {
    ++first;
    t.Unsubscribe(id1);  // itself
    t.Unsubscribe(id2);  // a later one on the same channel
  });
  id2 = t.Subscribe<sgad::ping_t>("SGAD_UNSUB", [&](const sgad::ping_t&, const MessageInfo&) { ++second; });
  t.Subscribe<sgad::ping_t>("SGAD_UNSUB", [&](const sgad::ping_t&, const MessageInfo&) { ++third; });
  for (int i = 0; i < 3; ++i) REQUIRE(t.Publish("SGAD_UNSUB", MakePing(i)));
  while (t.Handle(std::chrono::milliseconds(10)) > 0) {
  }
  CHECK(first == 1);
  CHECK(second == 0);
  CHECK(third == 3);
}

TEST_CASE("direct receive reads udpm only, and the mode is validated", "[transport]") {
  LcmConfig config = Memq();
  config.receive = "direct";
  CHECK_THROWS_WITH(Transport(config), Catch::Contains("lcm.receive 'direct' reads a udpm:// socket") &&
                                           Catch::Contains("memq://"));
  config.receive = "thread";
  CHECK_THROWS_WITH(ValidateConfig(config), Catch::Contains("receive") && Catch::Contains("direct"));
}

TEST_CASE("direct send writes udpm only, and the mode is validated", "[transport]") {
  LcmConfig config = Memq();
  config.send = "direct";
  CHECK_THROWS_WITH(Transport(config), Catch::Contains("lcm.send 'direct' writes a udpm:// socket") &&
                                           Catch::Contains("memq://"));
  config.send = "batch";
  CHECK_THROWS_WITH(ValidateConfig(config), Catch::Contains("send") && Catch::Contains("direct"));
}

TEST_CASE("a batch over memq is published one by one, in order, with the errors counted", "[transport]") {
  Transport t(Memq());
  std::vector<int64_t> got;
  t.Subscribe<sgad::ping_t>("SGAD_BATCH", [&](const sgad::ping_t& m, const MessageInfo&) { got.push_back(m.seq); });
  CHECK_FALSE(t.sends_direct());
  std::vector<OutgoingMessage> batch;
  for (int i = 0; i < 5; ++i) batch.push_back(Transport::Encode("SGAD_BATCH", MakePing(i)));
  CHECK(t.PublishBatch(batch) == 5);
  CHECK(t.PublishBatch({}) == 0);
  t.Handle(std::chrono::milliseconds(0));
  CHECK(got == std::vector<int64_t>{0, 1, 2, 3, 4});
  CHECK(t.publish_errors() == 0);
  sgad::ping_t bad = MakePing(9);
  bad.payload_size = 4;  // says 4, holds 3
  CHECK_THROWS_WITH(Transport::Encode("SGAD_BATCH", bad), Catch::Contains("cannot publish on SGAD_BATCH"));
}

TEST_CASE("publish_url needs udpm on both URLs and another port", "[transport]") {
  LcmConfig config = Memq();
  config.publish_url = "udpm://239.255.76.67:7668?ttl=0";
  CHECK_THROWS_WITH(Transport(config), Catch::Contains("lcm.publish_url") && Catch::Contains("memq://"));
  // Checked before any connection opens: the same port in another group would still hear
  // both sides under LCM 1.3, and a URL without a port names none.
  CHECK_THROWS_WITH(CheckPublishUrl("udpm://239.255.76.67:7667?ttl=0", "config", "udpm://239.255.76.99:7667?ttl=1"),
                    Catch::Contains("lcm.publish_url") && Catch::Contains("another port") &&
                        Catch::Contains("from lcm.url"));
  CHECK_THROWS_WITH(CheckPublishUrl("udpm://239.255.76.67:7667", "LCM_DEFAULT_URL", "udpm://239.255.76.67"),
                    Catch::Contains("names no port"));
  CHECK_THROWS_WITH(CheckPublishUrl("udpm://239.255.76.67:7667", "LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=1"),
                    Catch::Contains("from LCM_DEFAULT_URL"));
  CHECK_NOTHROW(CheckPublishUrl("udpm://239.255.76.67:7667", "config", "udpm://239.255.76.67:7668"));
  CHECK_NOTHROW(CheckPublishUrl("udpm://239.255.76.67:7667", "config", ""));
  CHECK(UdpmPort("udpm://239.255.76.67:7667?ttl=0") == 7667);
  CHECK(UdpmPort("udpm://239.255.76.67") == -1);
  CHECK(UdpmPort("udpm://239.255.76.67:76x7") == -1);
  CHECK(UdpmPort("memq://") == -1);
  // Equal to the URL (given, or resolved from LCM_DEFAULT_URL): one URL both ways.
  config.publish_url = "memq://";
  Transport same(config);
  CHECK(same.publish_url() == "memq://");
  int got = 0;
  same.Subscribe<sgad::ping_t>("SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++got; });
  same.Publish("SGAD_TEST", MakePing(0));
  same.Handle(std::chrono::milliseconds(20));
  CHECK(got == 1);
  ScopedEnv env("LCM_DEFAULT_URL", "memq://");
  config.url.clear();
  Transport resolved(config);
  CHECK(resolved.url() == "memq://");
  CHECK(resolved.publish_url() == "memq://");
}

TEST_CASE("publish lanes apply to udpm only and are validated", "[transport]") {
  LcmConfig config = Memq();
  config.publish_lanes = 4;
  Transport t(config);
  CHECK(t.publish_lanes() == 1);  // memq delivers only within one connection
  int got = 0;
  t.Subscribe<sgad::ping_t>("SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++got; });
  t.Publish("SGAD_TEST", MakePing(0));
  t.Handle(std::chrono::milliseconds(20));
  CHECK(got == 1);
  config.publish_lanes = 0;
  CHECK_THROWS_WITH(Transport(config), Catch::Contains("publish_lanes"));
  config.publish_lanes = 17;
  CHECK_THROWS_WITH(Transport(config), Catch::Contains("publish_lanes"));
}

TEST_CASE("unsubscribed handlers are not called", "[transport]") {
  Transport t(Memq());
  int calls = 0;
  const SubscriptionId id = t.Subscribe<sgad::ping_t>(
      "SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++calls; });
  t.Unsubscribe(id);
  t.Publish("SGAD_TEST", MakePing(0));
  t.Handle(std::chrono::milliseconds(20));
  CHECK(calls == 0);
  CHECK_THROWS_AS(t.stats(id), std::out_of_range);
}

TEST_CASE("channel names with regex metacharacters need regex mode", "[transport]") {
  Transport t(Memq());
  auto noop = [](const uint8_t*, size_t, const MessageInfo&) {};
  CHECK_THROWS_AS(t.SubscribeRaw("SGAD.*", noop), std::invalid_argument);
  CHECK_THROWS_AS(t.SubscribeRaw("A(B", noop, SubscribeOptions{0, true}), std::invalid_argument);
  CHECK_NOTHROW(t.SubscribeRaw("SGAD_.*", noop, SubscribeOptions{0, true}));
  CHECK_NOTHROW(t.SubscribeRaw("SGAD_OBS_sim-0", noop));
}

TEST_CASE("publishing from another thread while handling", "[transport]") {
  Transport t(Memq());
  int got = 0;
  t.Subscribe<sgad::ping_t>("SGAD_TEST", [&](const sgad::ping_t&, const MessageInfo&) { ++got; });
  std::thread publisher([&] {
    for (int i = 0; i < 200; ++i) t.Publish("SGAD_TEST", MakePing(i));
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got < 200 && std::chrono::steady_clock::now() < deadline) {
    t.Handle(std::chrono::milliseconds(10));
  }
  publisher.join();
  CHECK(got == 200);
}

TEST_CASE("the URL comes from config, then LCM_DEFAULT_URL, then LCM's default",
          "[transport]") {
  std::string source;
  {
    ScopedEnv env("LCM_DEFAULT_URL", "memq://");
    CHECK(ResolveLcmUrl("udpm://239.255.76.67:7667?ttl=1", &source) ==
          "udpm://239.255.76.67:7667?ttl=1");
    CHECK(source == "config");
    CHECK(ResolveLcmUrl("", &source) == "memq://");
    CHECK(source == "LCM_DEFAULT_URL");
    Transport t(LcmConfig{});
    CHECK(t.url() == "memq://");
  }
  {
    ScopedEnv env("LCM_DEFAULT_URL", nullptr);
    CHECK(ResolveLcmUrl("", &source) == kLcmBuiltinDefaultUrl);
    CHECK(source == "LCM default");
  }
}

TEST_CASE("a bad URL or config is an error with context", "[transport]") {
  LcmConfig bad;
  bad.url = "nosuchprovider://";
  CHECK_THROWS_WITH(Transport(bad), Catch::Contains("nosuchprovider://"));
  LcmConfig zero = Memq(0);
  CHECK_THROWS_WITH(Transport(zero), Catch::Contains("queue_capacity"));
}

}  // namespace sgad
