// The schema check before decoding, per message type: real encodings pass; every string
// and array length patched to a hostile value (0, negative, 2^28, 2^31-1, over its cap)
// is refused before lcm-gen's decoder runs; and a typed subscription over memq counts
// each as a decode error and survives (the handler is never called, Handle never throws).

#include "common/transport/wire_check.h"

#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include "common/transport/transport.h"
#include "tests/support/lcm_examples.h"

namespace sgad {
namespace {

using AllTypes = std::tuple<observation_t, action_chunk_t, sampler_settings_t, episode_event_t,
                            sim_command_t, policy_status_t, process_config_t, ping_t, episode_ack_t>;

template <typename Msg>
Msg Example() {
  Msg m{};
  Fill(m);
  return m;
}

void PutBig(std::vector<uint8_t>& bytes, size_t offset, int width, int64_t value) {
  for (int i = 0; i < width; ++i) {
    bytes[offset + static_cast<size_t>(i)] =
        static_cast<uint8_t>(static_cast<uint64_t>(value) >> (8 * (width - 1 - i)));
  }
}

/// Hostile values for one length: the findings' values and the cap's neighbourhood.
std::vector<int64_t> HostileValues(const WireLength& l, int64_t cap) {
  std::vector<int64_t> v = {0, -1, std::numeric_limits<int32_t>::min(), int64_t{1} << 28,
                            std::numeric_limits<int32_t>::max()};
  if (cap >= 0) v.push_back(l.is_string ? cap + 2 : cap + 1);
  if (l.bytes == 1) v = {-1, -128, 127};
  std::vector<int64_t> out;
  for (int64_t x : v) {
    if (x != l.value) out.push_back(x);
  }
  return out;
}

template <typename Msg>
void CheckType() {
  const std::vector<uint8_t> good = EncodeExample(Example<Msg>());
  const char* type = Msg::getTypeName();
  INFO(type);
  REQUIRE(HasWireSchema(type));
  REQUIRE(CheckWire(good.data(), good.size(), Msg::getHash(), type));
  // A zero-filled message (every length 0, every string empty) passes too.
  const std::vector<uint8_t> zero = EncodeExample(Msg{});
  CHECK(CheckWire(zero.data(), zero.size(), Msg::getHash(), type));

  // Truncations and a trailing byte fail; the decoder agrees on none of them passing.
  for (size_t n = 0; n < good.size(); ++n) {
    CHECK_FALSE(CheckWire(good.data(), n, Msg::getHash(), type));
  }
  std::vector<uint8_t> longer = good;
  longer.push_back(0);
  WireProblem problem;
  CHECK_FALSE(CheckWire(longer.data(), longer.size(), Msg::getHash(), type, &problem));
  CHECK(problem.key == std::string(type) + ".(end): trailing bytes");
  CHECK_FALSE(CheckWire(good.data(), good.size(), Msg::getHash() ^ 1, type));

  LcmConfig config;
  config.url = "memq://";
  config.queue_capacity = 4096;
  Transport t(config);
  int delivered = 0;
  const SubscriptionId id =
      t.Subscribe<Msg>("SGAD_WIRE", [&](const Msg&, const MessageInfo&) { ++delivered; });
  int64_t sent_bad = 0;
  for (const WireLength& l : WireLengths(good.data(), good.size(), Msg::getHash(), type)) {
    const size_t dot = l.field.rfind('.');
    const std::string leaf = dot == std::string::npos ? l.field : l.field.substr(dot + 1);
    int64_t cap = -1;
    if (l.field.find('.') == std::string::npos) cap = WireCap(type, leaf.c_str());
    for (int64_t value : HostileValues(l, cap)) {
      std::vector<uint8_t> bad = good;
      PutBig(bad, l.offset, l.bytes, value);
      INFO(l.field << " = " << value);
      WireProblem p;
      CHECK_FALSE(CheckWire(bad.data(), bad.size(), Msg::getHash(), type, &p));
      // A negative or over-cap length is named; 0 may surface at a later field instead.
      if (value < (l.is_string ? 1 : 0) || (cap >= 0 && value > cap)) {
        CHECK(p.message.find(l.field) != std::string::npos);
      }
      CHECK(t.PublishRaw("SGAD_WIRE", bad.data(), bad.size()));
      ++sent_bad;
    }
  }
  CHECK(sent_bad > 0);
  int handled = 0;
  while (int n = t.Handle(std::chrono::milliseconds(0))) handled += n;
  CHECK(handled == sent_bad);
  CHECK(delivered == 0);
  CHECK(t.stats(id).decode_errors == sent_bad);
  CHECK(t.stats(id).handler_errors == 0);
  // The subscription still serves a good message afterwards.
  REQUIRE(t.PublishRaw("SGAD_WIRE", good.data(), good.size()));
  t.Handle(std::chrono::milliseconds(100));
  CHECK(delivered == 1);
}

template <size_t... I>
void CheckAll(std::index_sequence<I...>) {
  (CheckType<std::tuple_element_t<I, AllTypes>>(), ...);
}

template <size_t... I>
void CheckAllSizesMatch(std::index_sequence<I...>) {
  auto one = [](auto m) {
    INFO(decltype(m)::getTypeName());
    CHECK(WireSizeProblem(m).empty());
  };
  (one(Example<std::tuple_element_t<I, AllTypes>>()), ...);
  (one(std::tuple_element_t<I, AllTypes>{}), ...);
}

}  // namespace

TEST_CASE("an array that disagrees with its length field is named, and never encoded or sent",
          "[wire]") {
  CheckAllSizesMatch(std::make_index_sequence<std::tuple_size_v<AllTypes>>());

  // A length field added to a list the sender forgot to fill (the encoder would read past
  // the end of the vector).
  policy_status_t status = Example<policy_status_t>();
  status.client_delay_steps.clear();
  CHECK(WireSizeProblem(status) == "policy_status_t.client_delay_steps: 0 entries where num_clients says 2");
  status.client_delay_steps = {0, 1, 2};
  CHECK(WireSizeProblem(status) == "policy_status_t.client_delay_steps: 3 entries where num_clients says 2");
  // A short row of a 2-D array, a negative length.
  action_chunk_t chunk = Example<action_chunk_t>();
  REQUIRE(chunk.actions.size() >= 2);
  chunk.actions[1].pop_back();
  CHECK_THAT(WireSizeProblem(chunk), Catch::StartsWith("action_chunk_t.actions[]: ") &&
                                         Catch::EndsWith(" where action_dim says " + std::to_string(chunk.action_dim)));
  ping_t ping = Example<ping_t>();
  ping.payload_size = -1;
  ping.payload.clear();
  CHECK(WireSizeProblem(ping) == "ping_t.payload: 0 entries where payload_size says -1");

  // Publish refuses it, naming channel and field, and sends nothing.
  LcmConfig config;
  config.url = "memq://";
  Transport t(config);
  int delivered = 0;
  t.Subscribe<policy_status_t>("SGAD_WIRE", [&](const policy_status_t&, const MessageInfo&) { ++delivered; });
  status.client_delay_steps.clear();
  CHECK_THROWS_WITH(t.Publish("SGAD_WIRE", status),
                    "cannot publish on SGAD_WIRE: policy_status_t.client_delay_steps: 0 entries where "
                    "num_clients says 2");
  CHECK_THROWS_AS(t.Publish("SGAD_WIRE", chunk), std::invalid_argument);
  while (t.Handle(std::chrono::milliseconds(20)) > 0) {
  }
  CHECK(delivered == 0);
  REQUIRE(t.Publish("SGAD_WIRE", Example<policy_status_t>()));
  t.Handle(std::chrono::milliseconds(100));
  CHECK(delivered == 1);
}

TEST_CASE("every message type refuses hostile lengths before decoding", "[wire]") {
  CheckAll(std::make_index_sequence<std::tuple_size_v<AllTypes>>());
}

TEST_CASE("2^26 chunk rows with action_dim 0 are refused without allocating", "[wire]") {
  action_chunk_t m = Example<action_chunk_t>();
  m.action_dim = 0;
  m.actions.assign(static_cast<size_t>(m.horizon), {});
  std::vector<uint8_t> bytes = EncodeExample(m);
  bool patched = false;
  for (const WireLength& l : WireLengths(bytes.data(), bytes.size(), action_chunk_t::getHash(), "action_chunk_t")) {
    if (l.field == "horizon") {
      PutBig(bytes, l.offset, 4, int64_t{1} << 26);
      patched = true;
    }
  }
  REQUIRE(patched);
  WireProblem p;
  CHECK_FALSE(CheckWire(bytes.data(), bytes.size(), action_chunk_t::getHash(), "action_chunk_t", &p));
  CHECK(p.key == "action_chunk_t.horizon: length over cap");
  CHECK(p.message.find("67108864") != std::string::npos);
}

TEST_CASE("strings and arrays over their .lcm caps are refused even when the bytes are there",
          "[wire]") {
  observation_t o = Example<observation_t>();
  o.client_id = std::string(static_cast<size_t>(WireCap("observation_t", "client_id")) + 1, 'x');
  std::vector<uint8_t> bytes = EncodeExample(o);
  WireProblem p;
  CHECK_FALSE(CheckWire(bytes.data(), bytes.size(), observation_t::getHash(), "observation_t", &p));
  CHECK(p.key == "observation_t.client_id: string over cap");
  o.client_id = std::string(static_cast<size_t>(WireCap("observation_t", "client_id")), 'x');
  bytes = EncodeExample(o);
  CHECK(CheckWire(bytes.data(), bytes.size(), observation_t::getHash(), "observation_t"));

  observation_t big = Example<observation_t>();
  big.state_dim = static_cast<int32_t>(WireCap("observation_t", "state_dim")) + 1;
  big.state.assign(static_cast<size_t>(big.state_dim), 1.0);
  bytes = EncodeExample(big);
  CHECK_FALSE(CheckWire(bytes.data(), bytes.size(), observation_t::getHash(), "observation_t", &p));
  CHECK(p.key == "observation_t.state_dim: length over cap");
}

TEST_CASE("a string without its NUL and an unknown type", "[wire]") {
  process_config_t m = Example<process_config_t>();
  std::vector<uint8_t> bytes = EncodeExample(m);
  const WireLength yaml = WireLengths(bytes.data(), bytes.size(), process_config_t::getHash(), "process_config_t").back();
  REQUIRE(yaml.field == "yaml");
  bytes[yaml.offset + 4 + static_cast<size_t>(yaml.value) - 1] = 'x';
  WireProblem p;
  CHECK_FALSE(CheckWire(bytes.data(), bytes.size(), process_config_t::getHash(), "process_config_t", &p));
  CHECK(p.key == "process_config_t.yaml: string not terminated");
  CHECK_THROWS_AS(CheckWire(bytes.data(), bytes.size(), 0, "no_such_t"), std::logic_error);
  CHECK(WireCap("sampler_settings_t", "name") == 64);
  CHECK(WireCap("observation_t", "obs_dim") == 65536);
  CHECK(WireCap("observation_t", "utime") == -1);
}

}  // namespace sgad
