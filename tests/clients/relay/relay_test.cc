// The relay over memq:// (each memq connection hears its own messages, as a
// multicast group does): forwarding, the seeded loss rate, echo suppression, delay.

#include <chrono>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "common/transport/transport.h"
#include "clients/relay/relay.h"

namespace sgad {
namespace {

LcmConfig Memq() {
  LcmConfig c;
  c.url = "memq://";
  c.queue_capacity = 100000;
  return c;
}

/// Counts raw messages heard on a transport, by channel.
struct Ear {
  explicit Ear(Transport& t) : t_(t) {
    SubscribeOptions any;
    any.regex = true;
    any.queue_capacity = 100000;
    id_ = t_.SubscribeRaw(".*", [this](const uint8_t*, size_t, const MessageInfo& info) {
      ++count;
      channels.push_back(info.channel);
    }, any);
  }
  ~Ear() { t_.Unsubscribe(id_); }
  Transport& t_;
  SubscriptionId id_ = 0;
  int count = 0;
  std::vector<std::string> channels;
};

/// Publishes `n` distinct messages on `from`, pumping the relay after each.
void Send(Transport& from, Relay& relay, int n, const std::string& channel = "X") {
  for (int i = 0; i < n; ++i) {
    const std::string bytes = channel + std::to_string(i);
    from.PublishRaw(channel, bytes.data(), bytes.size());
    relay.Pump(std::chrono::milliseconds(0));
  }
}

}  // namespace

TEST_CASE("without loss every message reaches every other port once, and no copy loops", "[relay]") {
  Transport a(Memq()), b(Memq()), c(Memq());
  Relay relay({&a, &b, &c}, 0.0, 1);
  Ear ea(a), eb(b), ec(c);
  Send(a, relay, 50, "FROM_A");
  Send(b, relay, 30, "FROM_B");
  for (int i = 0; i < 5; ++i) relay.Pump(std::chrono::milliseconds(1));
  a.Handle(std::chrono::milliseconds(0), 100000);
  b.Handle(std::chrono::milliseconds(0), 100000);
  c.Handle(std::chrono::milliseconds(0), 100000);
  // a hears its own 50 and b's 30; b its own 30 and a's 50; c both.
  CHECK(ea.count == 80);
  CHECK(eb.count == 80);
  CHECK(ec.count == 80);
  CHECK(relay.stats().received == 80);
  CHECK(relay.stats().forwarded == 160);
  CHECK(relay.stats().dropped == 0);
  CHECK(relay.stats().echoes == 160);  // every copy came back once and was not forwarded
}

TEST_CASE("loss drops copies at the given rate, the same copies for the same seed", "[relay]") {
  auto run = [](uint64_t seed) {
    Transport a(Memq()), b(Memq());
    Relay relay({&a, &b}, 0.3, seed);
    Ear eb(b);
    Send(a, relay, 2000);
    relay.Pump(std::chrono::milliseconds(1));
    b.Handle(std::chrono::milliseconds(0), 100000);
    return std::make_pair(relay.stats(), eb.count);
  };
  const auto [s1, heard1] = run(7);
  const auto s2 = run(7).first;
  const auto s3 = run(8).first;
  CHECK(s1.received == 2000);
  CHECK(s1.dropped + s1.forwarded == 2000);
  // 30% of 2000: 600, binomial sd ~20.5; +-5 sd.
  CHECK(s1.dropped > 500);
  CHECK(s1.dropped < 700);
  CHECK(heard1 == s1.forwarded);  // b hears every copy forwarded to it
  CHECK(s2.dropped == s1.dropped);
  CHECK(s3.dropped != s1.dropped);
}

TEST_CASE("a delayed copy is sent once its delay has passed", "[relay]") {
  Transport a(Memq()), b(Memq());
  Relay relay({&a, &b}, 0.0, 1, std::chrono::milliseconds(50));
  Ear eb(b);
  const std::string bytes = "hello";
  a.PublishRaw("X", bytes.data(), bytes.size());
  relay.Pump(std::chrono::milliseconds(5));
  b.Handle(std::chrono::milliseconds(0));
  CHECK(eb.count == 0);
  relay.Pump(std::chrono::milliseconds(80));
  b.Handle(std::chrono::milliseconds(0));
  CHECK(eb.count == 1);
}

TEST_CASE("the delay queue is bounded: beyond it the oldest copy goes early", "[relay]") {
  Transport a(Memq()), b(Memq());
  Relay relay({&a, &b}, 0.0, 1, std::chrono::seconds(10), 3);
  Ear eb(b);
  Send(a, relay, 5);
  b.Handle(std::chrono::milliseconds(0), 100);
  CHECK(relay.stats().early == 2);
  CHECK(eb.count == 2);  // the two oldest, at once; the other three wait their 10 s
  CHECK(eb.channels == std::vector<std::string>{"X", "X"});
}

TEST_CASE("the relay refuses a bad setup", "[relay]") {
  Transport a(Memq()), b(Memq());
  CHECK_THROWS_WITH(Relay({&a}, 0.1, 1), Catch::Contains("at least two ports"));
  CHECK_THROWS_WITH(Relay({&a, &b}, 1.5, 1), Catch::Contains("loss must be in [0, 1]"));
  CHECK_THROWS_WITH(Relay({&a, &b}, 0.0, 1, std::chrono::microseconds(-1)),
                    Catch::Contains("delay must not be negative"));
  CHECK_THROWS_WITH(Relay({&a, &b}, 0.0, 1, std::chrono::microseconds(0), 0),
                    Catch::Contains("max_delayed"));
}

}  // namespace sgad
