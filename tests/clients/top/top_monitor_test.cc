// sgad-top's receiver over memq://: statuses, observations, chunks, episode events and
// configs published on one in-process transport come out as table rows; bytes that are
// not messages are counted and survived.

#include "clients/top/top_monitor.h"

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "clients/top/top_view.h"
#include "common/messages/translate.h"
#include "common/transport/auth.h"
#include "common/transport/process_config.h"
#include "sgad/policy_status_t.hpp"

namespace sgad {
namespace {

TopConfig MemqConfig() {
  TopConfig config;
  config.lcm.url = "memq://";
  return config;
}

policy_status_t Status(int64_t seq, int64_t uptime_us, int64_t chunks) {
  policy_status_t m{};
  m.utime = NowUtime();
  m.seq = seq;
  m.service_id = "policy0";
  m.uptime_us = uptime_us;
  m.num_clients = 2;
  m.clients = {"sim0", "sim1"};
  m.client_delay_steps = {0, 2};
  m.chunks_served = chunks;
  m.latency_p50_us = 800;
  m.latency_p99_us = 2500;
  m.queue_depth = 0;
  m.batches = chunks / 2;
  m.window_batches = 4;
  m.batch_p50 = 2;
  m.batch_p90 = 2;
  m.batch_max = 2;
  m.out_of_order = 6;
  m.authenticated = false;
  return m;
}

Observation Obs(const std::string& client, int64_t seq, int step, bool held) {
  Observation o;
  o.utime = NowUtime();
  o.seq = seq;
  o.client_id = client;
  o.task = "push_t";
  o.episode_id = 0;
  o.episode_seed = 42;
  o.step = step;
  o.obs = {1.0, 2.0};
  o.action_horizon = 4;
  if (step > 0) o.action = {0.5, 0.5};
  o.held = held;
  return o;
}

ActionChunk Chunk(const std::string& client, int64_t obs_seq, int obs_step) {
  ActionChunk c;
  c.utime = NowUtime();
  c.client_id = client;
  c.episode_id = 0;
  c.obs_seq = obs_seq;
  c.obs_step = obs_step;
  c.horizon = 8;
  c.action_dim = 2;
  c.start_index = 1;
  c.actions.assign(16, 3.0);
  c.sampler.name = "random";
  c.candidate_distance = {0.0};
  c.chosen_index = 0;
  return c;
}

void Drain(TopMonitor& monitor) {
  while (monitor.Poll(std::chrono::milliseconds(5)) > 0) {
  }
}

}  // namespace

TEST_CASE("published statuses, observations and chunks become the rows of the tables", "[top]") {
  const TopConfig config = MemqConfig();
  Transport transport(config.lcm);
  TopMonitor monitor(config, transport);

  transport.Publish("SGAD_POLICY_STATUS", Status(0, 1'000'000, 10));
  PublishProcessConfig(transport, "SGAD_CONFIG", "sgad-policy", "policy0",
                       "server:\n  sampler:\n    name: coherence\n", 0);
  PublishProcessConfig(transport, "SGAD_CONFIG", "sgad-sim", "sim1", "clock: realtime\ntask: push_t\n", 0);
  PublishProcessConfig(transport, "SGAD_CONFIG", "sgad-logger", "/tmp/x.hdf5", "out: /tmp/x.hdf5\n", 0);
  EpisodeEvent start;
  start.kind = EpisodeEventKind::kStart;
  start.outcome.client_id = "sim1";
  start.outcome.task = "push_t";
  start.outcome.seed = 42;
  PublishMessage(transport, "SGAD_EPISODE", start);
  // sim0 runs lockstep (each chunk before the next observation); sim1 realtime, with the
  // answer to step 0 arriving after it published steps 1 and 2.
  for (int step = 0; step < 3; ++step) {
    PublishMessage(transport, "SGAD_OBS_sim0", Obs("sim0", step, step, step == 2));
    PublishMessage(transport, "SGAD_ACT_sim0", Chunk("sim0", step, step));
    PublishMessage(transport, "SGAD_OBS_sim1", Obs("sim1", step, step, false));
  }
  PublishMessage(transport, "SGAD_ACT_sim1", Chunk("sim1", 0, 0));
  Observation taken = Obs("sim1", 3, 3, false);  // it took that chunk at step 2: d = 2
  taken.delay_steps = 2;
  PublishMessage(transport, "SGAD_OBS_sim1", taken);
  transport.Publish("SGAD_POLICY_STATUS", Status(1, 2'000'000, 30));
  Drain(monitor);

  const TopSnapshot s = monitor.Snapshot(NowUtime());
  CHECK(s.url == "memq://");
  CHECK_FALSE(s.authenticated);
  CHECK(s.decode_errors == 0);
  CHECK(s.received == 17);
  REQUIRE(s.policies.size() == 1);
  const PolicyRow& p = s.policies[0];
  CHECK(p.id == "policy0");
  CHECK(p.client_count == 2);
  CHECK(p.chunk_rate == Approx(20.0));
  CHECK(p.latency_p99_ms == Approx(2.5));
  CHECK(p.sampler == "coherence");
  REQUIRE(s.simulators.size() == 2);
  const SimRow& lockstep = s.simulators[0];
  CHECK(lockstep.id == "sim0");
  CHECK(lockstep.step == 2);
  CHECK(lockstep.held == 1);
  CHECK(lockstep.chunks == 3);
  CHECK(lockstep.delay == 0);
  CHECK(lockstep.delay_max == 0);
  CHECK(lockstep.late == 0);
  CHECK(lockstep.rtt_ms >= 0);
  CHECK(lockstep.sampler == "random");  // from the chunks it is sent
  const SimRow& realtime = s.simulators[1];
  CHECK(realtime.id == "sim1");
  CHECK(realtime.clock == "realtime");
  CHECK(realtime.seed == 42);
  CHECK(realtime.delay == 2);
  CHECK(realtime.late == 1);
  REQUIRE(s.others.size() == 1);
  CHECK(s.others[0].process == "sgad-logger");

  // The screen shows both tables with these values.
  const std::vector<std::string> lines = RenderScreen(s, 160, 30);
  auto row = [&](const std::string& id) {
    for (const std::string& l : lines) {
      if (l.rfind(id + " ", 0) == 0) return l;
    }
    return std::string();
  };
  CHECK_THAT(row("policy0"), Catch::Matches("policy0 +ok +2 +20\\.0 +0\\.80 +2\\.50 .*coherence.*out_of_order=6"));
  CHECK_THAT(row("sim0"), Catch::Matches("sim0 +run +0 +2 +1 +0 +0 +0 .*"));
  CHECK_THAT(row("sim1"), Catch::Matches("sim1 +run +0 +3 +0 +1 +2 +2 .*realtime +push_t.*"));
}

TEST_CASE("bytes that are not messages are counted on every channel, never fatal", "[top]") {
  const TopConfig config = MemqConfig();
  Transport transport(config.lcm);
  TopMonitor monitor(config, transport);
  const std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  for (const char* channel : {"SGAD_POLICY_STATUS", "SGAD_OBS_sim0", "SGAD_ACT_sim0", "SGAD_EPISODE", "SGAD_CONFIG"}) {
    transport.PublishRaw(channel, junk.data(), junk.size());
  }
  // Decodes, but is inconsistent (obs_key sizes that do not add up): counted the same.
  observation_t bad = ToMessage(Obs("sim0", 0, 0, false));
  bad.num_obs_keys = 1;
  bad.obs_keys = {"k"};
  bad.obs_key_sizes = {7};
  transport.Publish("SGAD_OBS_sim0", bad);
  // A status whose client list is longer than its wire cap allows.
  policy_status_t big = Status(0, 1, 1);
  big.num_clients = 70000;
  big.clients.assign(70000, "c");
  big.client_delay_steps.assign(70000, 0);
  transport.Publish("SGAD_POLICY_STATUS", big);
  Drain(monitor);
  const TopSnapshot s = monitor.Snapshot(NowUtime());
  CHECK(s.decode_errors == 7);
  CHECK(s.policies.empty());
  CHECK(s.simulators.empty());
  CHECK_THAT(RenderScreen(s, 160, 30).back(), Catch::Contains("7 decode errors"));
}

TEST_CASE("with a deployment key it verifies what it reads, without one it cannot read keyed traffic",
          "[top]") {
  const std::string key = "/tmp/sgad_top_test_" + std::to_string(getpid()) + ".key";
  std::remove(key.c_str());
  WriteAuthKeyFile(key, false);
  TopConfig keyed = MemqConfig();
  keyed.lcm.key_file = key;
  {
    Transport transport(keyed.lcm);
    TopMonitor monitor(keyed, transport);
    transport.Publish("SGAD_POLICY_STATUS", Status(0, 1'000'000, 10));  // sealed, then verified
    Drain(monitor);
    const TopSnapshot s = monitor.Snapshot(NowUtime());
    CHECK(s.authenticated);
    CHECK(s.policies.size() == 1);
    CHECK(s.decode_errors == 0);
    CHECK_THAT(RenderScreen(s, 120, 20).front(), Catch::Contains("auth on"));
  }
  // Keyed bytes reaching a monitor without the key: counted as decode errors, not shown.
  const TopConfig plain = MemqConfig();
  Transport transport(plain.lcm);
  TopMonitor monitor(plain, transport);
  const policy_status_t status = Status(0, 1'000'000, 10);
  std::vector<uint8_t> bytes(static_cast<size_t>(status.getEncodedSize()));
  status.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  AuthSealer sealer(LoadAuthKey(key));
  std::vector<uint8_t> sealed;
  sealer.Seal("SGAD_POLICY_STATUS", bytes.data(), bytes.size(), NowUtime(), sealed);
  transport.PublishRaw("SGAD_POLICY_STATUS", sealed.data(), sealed.size());
  Drain(monitor);
  const TopSnapshot s = monitor.Snapshot(NowUtime());
  CHECK_FALSE(s.authenticated);
  CHECK(s.policies.empty());
  CHECK(s.decode_errors == 1);
  std::remove(key.c_str());
}

}  // namespace sgad
