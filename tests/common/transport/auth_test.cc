#include "common/transport/auth.h"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "common/transport/event_log.h"
#include "common/transport/transport.h"
#include "sgad/ping_t.hpp"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

constexpr int64_t kSecond = 1000000;
constexpr int64_t kNow = 1765000000LL * kSecond;  // a fixed receiver clock, microseconds

AuthKey KeyOf(uint8_t fill) {
  AuthKey k;
  k.bytes.fill(fill);
  return k;
}

std::vector<uint8_t> Payload() { return {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}; }

/// Seals the test payload on `channel` at `utime`.
std::vector<uint8_t> Sealed(AuthSealer& sealer, const std::string& channel = "SGAD_ACT_sim0",
                            int64_t utime = kNow) {
  const std::vector<uint8_t> p = Payload();
  std::vector<uint8_t> out;
  sealer.Seal(channel, p.data(), p.size(), utime, out);
  return out;
}

AuthReject Open(AuthVerifier& v, const std::vector<uint8_t>& m, const std::string& channel = "SGAD_ACT_sim0",
                int64_t now = kNow) {
  size_t n = 0;
  return v.Open(channel, m.data(), m.size(), now, &n);
}

std::string WriteFile(const std::string& name, const std::string& text, mode_t mode) {
  const std::string path = testing::TestTempPath("auth_test", name).string();
  std::remove(path.c_str());
  std::ofstream(path) << text;
  REQUIRE(chmod(path.c_str(), mode) == 0);
  return path;
}

}  // namespace

TEST_CASE("a sealed message opens to its payload with its session, seq and time", "[auth]") {
  AuthSealer sealer(KeyOf(7), 0x1122334455667788ULL, 5);
  const std::vector<uint8_t> m = Sealed(sealer);
  REQUIRE(m.size() == Payload().size() + kAuthTrailerBytes);
  CHECK(std::memcmp(m.data(), Payload().data(), Payload().size()) == 0);  // payload first, unchanged
  CHECK(HasAuthTrailer(m.data(), m.size()));
  AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
  size_t n = 0;
  AuthTrailer t;
  REQUIRE(v.Open("SGAD_ACT_sim0", m.data(), m.size(), kNow, &n, &t) == AuthReject::kNone);
  CHECK(n == Payload().size());
  CHECK(t.session == 0x1122334455667788ULL);
  CHECK(t.seq == 5);
  CHECK(t.utime == kNow);
  // The next message has the next sequence number.
  REQUIRE(v.Open("SGAD_ACT_sim0", Sealed(sealer).data(), m.size(), kNow, &n, &t) == AuthReject::kNone);
  CHECK(t.seq == 6);
}

TEST_CASE("two sealers have different random sessions", "[auth]") {
  AuthSealer a(KeyOf(1)), b(KeyOf(1));
  CHECK(a.session() != b.session());
}

TEST_CASE("tampering with any byte, the channel or the key fails the MAC", "[auth]") {
  AuthSealer sealer(KeyOf(7), 42, 0);
  const std::vector<uint8_t> good = Sealed(sealer);
  SECTION("every single byte flipped") {
    for (size_t i = 0; i < good.size(); ++i) {
      std::vector<uint8_t> bad = good;
      bad[i] ^= 0x01;
      AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
      const AuthReject r = Open(v, bad);
      INFO("byte " << i);
      // The magic's bytes make it look unauthenticated; every other byte is a bad MAC.
      CHECK(r == (i >= Payload().size() && i < Payload().size() + 4 ? AuthReject::kMissing : AuthReject::kBadMac));
    }
  }
  SECTION("another channel") {
    AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
    CHECK(Open(v, good, "SGAD_ACT_sim1") == AuthReject::kBadMac);
    CHECK(Open(v, good, "SGAD_ACT_sim0") == AuthReject::kNone);  // the failure marked nothing seen
  }
  SECTION("another key") {
    AuthVerifier v(KeyOf(8), 2 * kSecond, 8);
    CHECK(Open(v, good) == AuthReject::kBadMac);
  }
  SECTION("a payload byte moved into the channel name") {
    // Length prefixes: channel "ab" + payload "c..." differs from channel "abc" + "...".
    AuthSealer s2(KeyOf(7), 43, 0);
    const uint8_t bytes[] = {'c', 1, 2};
    std::vector<uint8_t> m;
    s2.Seal("ab", bytes, sizeof(bytes), kNow, m);
    std::vector<uint8_t> shifted(m.begin() + 1, m.end());
    AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
    size_t n = 0;
    CHECK(v.Open("abc", shifted.data(), shifted.size(), kNow, &n) == AuthReject::kBadMac);
  }
  SECTION("truncated or missing trailer") {
    AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
    const std::vector<uint8_t> plain = Payload();
    CHECK(Open(v, plain) == AuthReject::kMissing);
    const std::vector<uint8_t> cut(good.begin(), good.end() - 1);
    CHECK(Open(v, cut) != AuthReject::kNone);
    const std::vector<uint8_t> empty;
    CHECK(Open(v, empty) == AuthReject::kMissing);
  }
}

TEST_CASE("the empty payload is authenticated too", "[auth]") {
  AuthSealer sealer(KeyOf(3), 9, 0);
  std::vector<uint8_t> m;
  sealer.Seal("C", nullptr, 0, kNow, m);
  AuthVerifier v(KeyOf(3), kSecond, 4);
  size_t n = 99;
  CHECK(v.Open("C", m.data(), m.size(), kNow, &n) == AuthReject::kNone);
  CHECK(n == 0);
}

TEST_CASE("a replayed message is rejected, also after the window moved on", "[auth]") {
  AuthSealer sealer(KeyOf(7), 42, 0);
  AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
  const std::vector<uint8_t> first = Sealed(sealer);
  CHECK(Open(v, first) == AuthReject::kNone);
  CHECK(Open(v, first) == AuthReject::kReplayed);
  std::vector<std::vector<uint8_t>> later;
  for (int i = 0; i < 10; ++i) later.push_back(Sealed(sealer));
  for (const auto& m : later) CHECK(Open(v, m) == AuthReject::kNone);
  for (const auto& m : later) CHECK(Open(v, m) == AuthReject::kReplayed);
  CHECK(Open(v, first) == AuthReject::kReplayed);
}

TEST_CASE("the replay window: reordering inside it is accepted once, behind it is too old", "[auth]") {
  const int64_t w = kAuthReplayWindow;
  AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
  const auto at = [](int64_t seq) {
    AuthSealer s(KeyOf(7), 42, seq);
    return Sealed(s);
  };
  CHECK(Open(v, at(w)) == AuthReject::kNone);         // highest = w
  CHECK(Open(v, at(1)) == AuthReject::kNone);         // w - 1 behind: the window's last slot
  CHECK(Open(v, at(1)) == AuthReject::kReplayed);
  CHECK(Open(v, at(0)) == AuthReject::kTooOld);       // w behind: just outside
  CHECK(Open(v, at(w - 1)) == AuthReject::kNone);     // reordered by one
  CHECK(Open(v, at(2 * w + 5)) == AuthReject::kNone); // a jump beyond the window clears it
  CHECK(Open(v, at(w + 6)) == AuthReject::kNone);     // w - 1 behind the new highest, never seen
  CHECK(Open(v, at(w + 5)) == AuthReject::kTooOld);
  CHECK(Open(v, at(2 * w + 5)) == AuthReject::kReplayed);
  CHECK(Open(v, at(2 * w + 6)) == AuthReject::kNone); // shift by one keeps the earlier bits
  CHECK(Open(v, at(2 * w + 5)) == AuthReject::kReplayed);
  CHECK(Open(v, at(w + 6)) == AuthReject::kTooOld);   // now w behind: out of the window
}

TEST_CASE("messages too far from the receiver's clock are rejected at the bound", "[auth]") {
  AuthSealer sealer(KeyOf(7), 42, 0);
  AuthVerifier v(KeyOf(7), 2 * kSecond, 8);
  CHECK(Open(v, Sealed(sealer, "C", kNow - 2 * kSecond - 1), "C") == AuthReject::kClockSkew);
  CHECK(Open(v, Sealed(sealer, "C", kNow + 2 * kSecond + 1), "C") == AuthReject::kClockSkew);
  CHECK(Open(v, Sealed(sealer, "C", kNow - 2 * kSecond), "C") == AuthReject::kNone);
  CHECK(Open(v, Sealed(sealer, "C", kNow + 2 * kSecond), "C") == AuthReject::kNone);
  // A recorded message replayed into a fresh receiver later than the bound.
  AuthVerifier fresh(KeyOf(7), 2 * kSecond, 8);
  const std::vector<uint8_t> recorded = Sealed(sealer, "C", kNow);
  CHECK(Open(fresh, recorded, "C", kNow + 3 * kSecond) == AuthReject::kClockSkew);
  CHECK(fresh.sessions() == 0);
}

TEST_CASE("sessions are bounded, an evicted session's messages are not accepted again", "[auth]") {
  const int max_sessions = 4;
  AuthVerifier v(KeyOf(7), 2 * kSecond, max_sessions);
  std::vector<std::vector<uint8_t>> firsts;
  for (uint64_t s = 1; s <= 100; ++s) {
    AuthSealer sealer(KeyOf(7), s, 0);
    firsts.push_back(Sealed(sealer, "C", kNow + static_cast<int64_t>(s)));
    CHECK(Open(v, firsts.back(), "C", kNow + static_cast<int64_t>(s)) == AuthReject::kNone);
    CHECK(v.sessions() <= static_cast<size_t>(max_sessions));
  }
  CHECK(v.sessions() == static_cast<size_t>(max_sessions));
  CHECK(v.evictions() == 100 - max_sessions);
  // Every earlier message is refused: the tracked ones as replays, the evicted ones as
  // older than the eviction.
  for (size_t i = 0; i < firsts.size(); ++i) {
    INFO("session " << i + 1);
    const AuthReject r = Open(v, firsts[i], "C", kNow + 200);
    CHECK(r == (i + max_sessions >= firsts.size() ? AuthReject::kReplayed : AuthReject::kTooOld));
  }
  // A new session sending now is still accepted.
  AuthSealer newcomer(KeyOf(7), 1000, 0);
  CHECK(Open(v, Sealed(newcomer, "C", kNow + 300), "C", kNow + 300) == AuthReject::kNone);
}

TEST_CASE("the least recently heard session is the one evicted", "[auth]") {
  AuthVerifier v(KeyOf(7), 2 * kSecond, 2);
  AuthSealer a(KeyOf(7), 1, 0), b(KeyOf(7), 2, 0), c(KeyOf(7), 3, 0);
  CHECK(Open(v, Sealed(a, "C", kNow), "C", kNow) == AuthReject::kNone);
  CHECK(Open(v, Sealed(b, "C", kNow + 1), "C", kNow + 1) == AuthReject::kNone);
  const std::vector<uint8_t> a2 = Sealed(a, "C", kNow + 2);
  CHECK(Open(v, a2, "C", kNow + 2) == AuthReject::kNone);  // a heard after b
  CHECK(Open(v, Sealed(c, "C", kNow + 3), "C", kNow + 3) == AuthReject::kNone);  // evicts b
  CHECK(Open(v, a2, "C", kNow + 4) == AuthReject::kReplayed);  // a is still tracked
  CHECK(Open(v, Sealed(b, "C", kNow + 5), "C", kNow + 5) == AuthReject::kNone);  // b, later: new
}

TEST_CASE("key files: hex and base64 load, bad modes and contents are refused by name", "[auth]") {
  const std::string hex(64, 'a');
  const AuthKey k = LoadAuthKey(WriteFile("hex.key", hex + "\n", 0600));
  CHECK(k.bytes[0] == 0xaa);
  CHECK(k.bytes[31] == 0xaa);
  // 32 bytes of 0xaa in base64.
  const AuthKey b = LoadAuthKey(WriteFile("b64.key", "qqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqo=\n", 0400));
  CHECK(b.bytes == k.bytes);
  CHECK_THROWS_WITH(LoadAuthKey(WriteFile("world.key", hex, 0644)),
                    Catch::Contains("world.key") && Catch::Contains("0644") && Catch::Contains("chmod 600"));
  CHECK_THROWS_WITH(LoadAuthKey(WriteFile("group.key", hex, 0640)), Catch::Contains("group or others"));
  CHECK_THROWS_WITH(LoadAuthKey(WriteFile("short.key", std::string(62, 'a'), 0600)),
                    Catch::Contains("short.key") && Catch::Contains("32-byte"));
  CHECK_THROWS_WITH(LoadAuthKey(WriteFile("text.key", "not a key at all", 0600)), Catch::Contains("32-byte"));
  CHECK_THROWS_WITH(LoadAuthKey(testing::TestTempPath("auth_test", "absent.key").string()),
                    Catch::Contains("absent.key") && Catch::Contains("No such file"));
  CHECK_THROWS_WITH(LoadAuthKey(testing::TestTempPath("auth_test", "").string()),
                    Catch::Contains("not a regular file"));
}

TEST_CASE("WriteAuthKeyFile writes a loadable 0600 key and refuses to overwrite", "[auth]") {
  const std::string path = testing::TestTempPath("auth_test", "new.key").string();
  std::remove(path.c_str());
  WriteAuthKeyFile(path, false);
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
  const AuthKey a = LoadAuthKey(path);
  CHECK_THROWS_WITH(WriteAuthKeyFile(path, false), Catch::Contains("exists"));
  WriteAuthKeyFile(path, true);
  const AuthKey b = LoadAuthKey(path);
  CHECK(a.bytes != b.bytes);
}

TEST_CASE("a keyed transport authenticates over memq and drops the unauthenticated", "[auth][transport]") {
  const std::string key_path = WriteFile("memq.key", std::string(64, '5'), 0600);
  LcmConfig keyed;
  keyed.url = "memq://";
  keyed.key_file = key_path;
  Transport t(keyed);
  CHECK(t.authenticated());
  int got = 0;
  const SubscriptionId id = t.Subscribe<ping_t>("PING", [&](const ping_t& p, const MessageInfo& info) {
    CHECK(p.seq == got);
    CHECK(info.size == static_cast<size_t>(p.getEncodedSize()));  // the trailer is stripped
    ++got;
  });
  ping_t p{};
  p.sender = "me";
  for (int i = 0; i < 3; ++i) {
    p.seq = i;
    p.utime = NowUtime();
    CHECK(t.Publish("PING", p));
  }
  // Unauthenticated bytes of a valid ping: no trailer.
  p.seq = 3;
  std::vector<uint8_t> plain(static_cast<size_t>(p.getEncodedSize()));
  p.encode(plain.data(), 0, static_cast<int>(plain.size()));
  CHECK(t.PublishRaw("PING", plain.data(), plain.size()));  // sealed by t: accepted (seq 3)
  while (t.Handle(std::chrono::milliseconds(10)) > 0) {
  }
  CHECK(got == 4);
  CHECK(t.stats(id).received == 4);
  CHECK(t.stats(id).auth.total() == 0);

  // Trailered bytes reaching a keyless transport fail to decode, with an error that says why.
  AuthSealer foreign(KeyOf(9));
  std::vector<uint8_t> sealed;
  foreign.Seal("PING", plain.data(), plain.size(), NowUtime(), sealed);
  LcmConfig keyless;
  keyless.url = "memq://";
  Transport u(keyless);
  const SubscriptionId uid = u.Subscribe<ping_t>("PING", [&](const ping_t&, const MessageInfo&) { FAIL("decoded"); });
  u.PublishRaw("PING", sealed.data(), sealed.size());
  u.Handle(std::chrono::milliseconds(10));
  CHECK(u.stats(uid).decode_errors == 1);
  CHECK_THAT(u.stats(uid).last_error, Catch::Contains("authentication trailer"));
  CHECK_FALSE(u.authenticated());
}

TEST_CASE("a keyed transport drops forged, replayed, stale and plain messages before the handler",
          "[auth][transport]") {
  // LCM's file:// provider plays a log into a transport, so the bytes it delivers are the
  // ones written here, not sealed by the transport itself.
  const std::string key_path = WriteFile("inject.key", std::string(64, '5'), 0600);
  const AuthKey key = LoadAuthKey(key_path);
  const std::string log_path = testing::TestTempPath("auth_test", "inject.lcmlog").string();
  ping_t p{};
  p.sender = "attacker";
  std::vector<uint8_t> plain(static_cast<size_t>(p.getEncodedSize()));
  p.encode(plain.data(), 0, static_cast<int>(plain.size()));
  const int64_t now = NowUtime();
  {
    EventLogWriter log(log_path);
    AuthSealer good(key, 77, 0), wrong(KeyOf(9), 78, 0);
    std::vector<uint8_t> m;
    good.Seal("PING", plain.data(), plain.size(), now, m);
    log.Write("PING", m.data(), m.size(), now);           // accepted
    log.Write("PING", m.data(), m.size(), now + 1);       // replayed
    log.Write("PING", plain.data(), plain.size(), now + 2);  // missing
    std::vector<uint8_t> forged;
    wrong.Seal("PING", plain.data(), plain.size(), now, forged);
    log.Write("PING", forged.data(), forged.size(), now + 3);  // bad_mac
    std::vector<uint8_t> tampered = m;
    tampered[0] ^= 1;
    log.Write("PING", tampered.data(), tampered.size(), now + 4);  // bad_mac
    std::vector<uint8_t> other_channel;
    good.Seal("PONG", plain.data(), plain.size(), now, other_channel);
    log.Write("PING", other_channel.data(), other_channel.size(), now + 5);  // bad_mac
    std::vector<uint8_t> old;
    good.Seal("PING", plain.data(), plain.size(), now - 10 * kSecond, old);
    log.Write("PING", old.data(), old.size(), now + 6);   // clock_skew
    std::vector<uint8_t> next;
    good.Seal("PING", plain.data(), plain.size(), now + 7, next);
    log.Write("PING", next.data(), next.size(), now + 7);  // accepted
  }
  LcmConfig keyed;
  keyed.url = "file://" + log_path + "?speed=0";
  keyed.key_file = key_path;
  Transport t(keyed);
  int handled = 0;
  const SubscriptionId id = t.Subscribe<ping_t>("PING", [&](const ping_t& m, const MessageInfo&) {
    CHECK(m.sender == "attacker");
    ++handled;
  });
  for (int i = 0; i < 50 && t.stats(id).received + t.stats(id).auth.total() < 8; ++i) {
    try {
      t.Handle(std::chrono::milliseconds(20));
    } catch (const TransportError&) {
      break;  // the file provider reports the end of the log as a failure
    }
  }
  const SubscriptionStats s = t.stats(id);
  CHECK(handled == 2);
  CHECK(s.received == 2);
  CHECK(s.decode_errors == 0);
  CHECK(s.auth.replayed == 1);
  CHECK(s.auth.missing == 1);
  CHECK(s.auth.bad_mac == 3);
  CHECK(s.auth.clock_skew == 1);
  CHECK(s.auth.too_old == 0);
  CHECK(t.auth_rejections().total() == 6);
  CHECK_THAT(s.last_error, Catch::Contains("unauthenticated message dropped"));
  t.Unsubscribe(id);
  CHECK(t.auth_rejections().total() == 6);  // kept after the subscription is gone
  std::remove(log_path.c_str());
}

TEST_CASE("a keyed transport refuses a world-readable key file by name", "[auth][transport]") {
  LcmConfig keyed;
  keyed.url = "memq://";
  keyed.key_file = WriteFile("open.key", std::string(64, '5'), 0604);
  CHECK_THROWS_WITH(Transport(keyed), Catch::Contains("open.key") && Catch::Contains("chmod 600"));
}

}  // namespace sgad
