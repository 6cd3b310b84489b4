// The policy node over memq://: observations in, chunks out, bad input counted.

#include "service/lcm/policy_node.h"

#include <algorithm>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "service/samplers/sampler_settings.h"
#include "tests/support/test_policies.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"

namespace sgad {
namespace {

constexpr int kA = 2, kH = 8, kTo = 2, kO = 3;

Policy MakePolicy() { return testing::ServedTestPolicy(); }

observation_t Obs(const std::string& client, int step, int64_t seq, int action_horizon = 4) {
  observation_t m{};
  m.utime = NowUtime();
  m.seq = seq;
  m.client_id = client;
  m.task = "toy";
  m.episode_id = 0;
  m.step = step;
  m.sim_utime = 0;
  m.obs_dim = kO;
  m.obs = {0.1, 0.2, 0.3};
  m.reward = 0;
  m.success = false;
  m.done = false;
  m.wants_chunk = true;
  m.action_horizon = action_horizon;
  m.action_dim = 0;
  m.held = false;
  m.state_dim = 0;
  m.drift_dim = 0;
  return m;
}

struct Fixture {
  explicit Fixture(const SamplerConfig& sampler = SamplerConfig(),
                   PolicyNodeConfig node_config = PolicyNodeConfig())
      : transport(Memq()), policy(MakePolicy()), config(std::move(node_config)) {
    config.lcm.url = "memq://";
    config.server.sampler = sampler;
    node = std::make_unique<PolicyNode>(config, transport, policy, nullptr, "yaml: here\n");
    transport.Subscribe<action_chunk_t>(
        "SGAD_ACT_sim0", [this](const action_chunk_t& m, const MessageInfo&) { chunks.push_back(m); });
    transport.Subscribe<policy_status_t>(
        "SGAD_POLICY_STATUS", [this](const policy_status_t& m, const MessageInfo&) { status.push_back(m); });
  }
  static LcmConfig Memq() {
    LcmConfig c;
    c.url = "memq://";
    return c;
  }
  void Spin(int times = 5) {
    for (int i = 0; i < times; ++i) node->SpinOnce(std::chrono::milliseconds(5));
  }

  Transport transport;
  Policy policy;
  PolicyNodeConfig config;
  std::unique_ptr<PolicyNode> node;
  std::vector<action_chunk_t> chunks;
  std::vector<policy_status_t> status;
};

}  // namespace

TEST_CASE("an observation on SGAD_OBS_<client> is answered on SGAD_ACT_<client>", "[policy_node]") {
  Fixture f;
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 0));
  f.Spin();
  REQUIRE(f.chunks.size() == 1);
  const action_chunk_t& c = f.chunks[0];
  CHECK(c.client_id == "sim0");
  CHECK(c.obs_seq == 0);
  CHECK(c.horizon == kH);
  CHECK(c.action_dim == kA);
  CHECK(c.start_index == kTo - 1);
  CHECK(c.actions.size() == static_cast<size_t>(kH));
  CHECK(c.sampler.name == "random");
  CHECK(c.sampler.scheduler == "ddim");
  CHECK(c.latency_us >= 0);
  CHECK(c.num_candidates == 1);
  CHECK(c.candidate_distance == std::vector<double>{0.0});  // no prior on the first decision
  CHECK(c.chosen_index == 0);
}

TEST_CASE("garbage, wrong sizes, NaN and impostors are counted and survived", "[policy_node]") {
  Fixture f;
  const uint8_t garbage[] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  f.transport.PublishRaw("SGAD_OBS_sim0", garbage, sizeof(garbage));
  observation_t wrong = Obs("sim0", 0, 0);
  wrong.obs_dim = 2;
  wrong.obs = {1, 2};
  f.transport.Publish("SGAD_OBS_sim0", wrong);
  observation_t nan = Obs("sim0", 0, 1);
  nan.obs[0] = std::numeric_limits<double>::quiet_NaN();
  f.transport.Publish("SGAD_OBS_sim0", nan);
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim9", 0, 2));  // client id differs from channel
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 3));  // a good one
  f.Spin();
  CHECK(f.chunks.size() == 1);
  const ServerStats s = f.node->stats();
  CHECK(s.malformed == 4);
  CHECK(s.chunks_served == 1);
  f.node->PublishStatus();
  f.Spin(2);
  REQUIRE_FALSE(f.status.empty());
  CHECK(f.status.back().malformed == 4);
  CHECK(f.status.back().chunks_served == 1);
  CHECK(f.status.back().num_clients == 1);
}

TEST_CASE("the effective config is published with the heartbeat", "[policy_node]") {
  Fixture f;
  std::vector<process_config_t> configs;
  f.transport.Subscribe<process_config_t>(
      "SGAD_CONFIG", [&](const process_config_t& m, const MessageInfo&) { configs.push_back(m); });
  f.node->PublishStatus();
  f.Spin(2);
  REQUIRE_FALSE(configs.empty());
  CHECK(configs[0].process == "sgad-policy");
  CHECK(configs[0].yaml == "yaml: here\n");
}

TEST_CASE("sampler.action_horizon is the h the observation says the client executes", "[policy_node]") {
  Fixture f;  // the policy was trained with h = 4
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 0, 1));
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 1, 1, 1));
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 4, 2, 7));  // H - To + 1 = 7: the largest
  f.Spin();
  REQUIRE(f.chunks.size() == 3);
  CHECK(f.chunks[0].sampler.action_horizon == 1);
  CHECK(f.chunks[1].sampler.action_horizon == 1);
  CHECK(f.chunks[2].sampler.action_horizon == 7);
}

TEST_CASE("an action horizon outside 1..H-To+1 is refused and counted", "[policy_node]") {
  Fixture f;
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 0, 0));  // unset
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 1, 1, 8));  // > H - To + 1 = 7
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 2, 2, -3));  // refused by the message layer
  f.Spin();
  CHECK(f.chunks.empty());
  const ServerStats s = f.node->stats();
  CHECK(s.bad_action_horizon == 2);
  CHECK(s.malformed == 3);  // both of those, and the undecodable negative one
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 3, 3, 4));
  f.Spin();
  CHECK(f.chunks.size() == 1);
  f.node->PublishStatus();
  f.Spin(2);
  REQUIRE_FALSE(f.status.empty());
  CHECK(f.status.back().malformed == 3);
}

TEST_CASE("sampler.decay, beta and ema_lambda are what the sampler used", "[policy_node]") {
  SamplerConfig selfgad("selfgad");
  selfgad.settings<SelfGadSettings>().beta = 12.0;
  selfgad.settings<SelfGadSettings>().guidance_decay = 0.3;
  selfgad.settings<SelfGadSettings>().coherence_decay = 0.7;
  SamplerConfig coherence("coherence", 2);
  coherence.settings<CoherenceSettings>().coherence_decay = 0.7;
  SamplerConfig ema("ema");
  ema.settings<EmaSettings>().ema_lambda = 0.25;
  struct Expected {
    SamplerConfig sampler;
    double decay, beta, ema_lambda;
  };
  for (const Expected& e : {Expected{selfgad, 0.3, 12.0, 0.0}, Expected{coherence, 0.7, 0.0, 0.0},
                            Expected{ema, 0.0, 0.0, 0.25}, Expected{SamplerConfig(), 0.0, 0.0, 0.0}}) {
    Fixture f(e.sampler);
    f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 0));
    f.Spin();
    REQUIRE(f.chunks.size() == 1);
    INFO(e.sampler.name);
    CHECK(f.chunks[0].sampler.name == e.sampler.name);
    CHECK(f.chunks[0].sampler.decay == e.decay);
    CHECK(f.chunks[0].sampler.beta == e.beta);
    CHECK(f.chunks[0].sampler.ema_lambda == e.ema_lambda);
  }
}

TEST_CASE("num_candidates is N, and candidate_distance and chosen_index follow it", "[policy_node]") {
  Fixture f(SamplerConfig("coherence", 4));
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 0, 0));
  f.Spin();
  f.transport.Publish("SGAD_OBS_sim0", Obs("sim0", 4, 1));
  f.Spin();
  REQUIRE(f.chunks.size() == 2);
  // The first decision of an episode: N candidates, no prior, so every distance is 0 and
  // the first candidate is chosen.
  CHECK(f.chunks[0].num_candidates == 4);
  CHECK(f.chunks[0].candidate_distance == std::vector<double>(4, 0.0));
  CHECK(f.chunks[0].chosen_index == 0);
  // Then the candidate nearest the prior.
  const action_chunk_t& c = f.chunks[1];
  CHECK(c.num_candidates == 4);
  REQUIRE(c.candidate_distance.size() == 4u);
  for (double d : c.candidate_distance) CHECK(d > 0.0);
  const auto nearest = std::min_element(c.candidate_distance.begin(), c.candidate_distance.end());
  CHECK(c.chosen_index == static_cast<int>(nearest - c.candidate_distance.begin()));
}

TEST_CASE("a recorded stream replayed back-to-back with the replay config gets every chunk",
          "[policy_node]") {
  // Two clients, three episodes each, decisions every 4 steps, recorded an hour ago.
  const int64_t recorded = NowUtime() - 3600LL * 1000 * 1000;
  std::vector<observation_t> stream;
  int64_t seq = 0;
  for (int64_t episode = 0; episode < 3; ++episode) {
    for (int step = 0; step < 12; ++step) {
      for (const std::string client : {"sim0", "sim1"}) {
        observation_t m = Obs(client, step, seq++);
        m.utime = recorded + seq * 100000;
        m.episode_id = episode;
        m.episode_seed = 10 * episode + (client == "sim0" ? 1 : 2);
        m.obs = {0.1 * static_cast<double>(episode), 0.05 * step, client == "sim0" ? 0.3 : -0.3};
        m.wants_chunk = step % 4 == 0;
        stream.push_back(m);
      }
    }
  }
  const int expected = 3 * 3 * 2;
  auto run = [&](const PolicyNodeConfig& config, bool back_to_back) {
    Fixture f(SamplerConfig("selfgad"), config);
    std::vector<action_chunk_t> all;
    f.transport.Subscribe<action_chunk_t>(
        "SGAD_ACT_sim1", [&](const action_chunk_t& m, const MessageInfo&) { all.push_back(m); });
    for (const observation_t& m : stream) {
      f.transport.Publish("SGAD_OBS_" + m.client_id, m);
      if (!back_to_back) f.Spin(1);  // lockstep: each answered before the next is sent
    }
    f.Spin(10);
    for (const action_chunk_t& c : f.chunks) all.push_back(c);
    std::sort(all.begin(), all.end(), [](const action_chunk_t& a, const action_chunk_t& b) {
      return a.obs_seq < b.obs_seq;
    });
    return std::make_pair(all, f.node->stats());
  };
  const PolicyNodeConfig replay =
      LoadConfig<PolicyNodeConfig>(std::string(SGAD_SOURCE_DIR) + "/configs/service/replay.yaml");
  CHECK(replay.server.max_obs_age_s == 0.0);
  const auto [paced, paced_stats] = run(replay, false);
  const auto [flood, flood_stats] = run(replay, true);
  CHECK(paced_stats.stale == 0);
  CHECK(flood_stats.stale == 0);
  REQUIRE(paced.size() == static_cast<size_t>(expected));
  REQUIRE(flood.size() == paced.size());
  for (size_t i = 0; i < paced.size(); ++i) {
    INFO("chunk " << i);
    CHECK(flood[i].obs_seq == paced[i].obs_seq);
    CHECK(flood[i].actions == paced[i].actions);
  }
  // With the defaults the same recording is stale: nothing is answered.
  const auto [none, none_stats] = run(PolicyNodeConfig(), true);
  CHECK(none.empty());
  CHECK(none_stats.stale == static_cast<int64_t>(stream.size()));
}

}  // namespace sgad

namespace sgad {

TEST_CASE("chunks carry their batch's size and compute time, the status reports batch sizes",
          "[policy_node]") {
  Fixture f;
  for (int i = 0; i < 3; ++i) f.transport.Publish("SGAD_OBS_sim" + std::to_string(i), Obs("sim" + std::to_string(i), 0, 0));
  f.Spin();
  REQUIRE(f.chunks.size() == 1);
  const action_chunk_t& c = f.chunks[0];
  CHECK(c.batch_size == 3);
  CHECK(c.compute_us > 0);
  CHECK(c.queue_us >= 0);
  CHECK(c.latency_us >= c.compute_us);
  f.node->PublishStatus();
  f.transport.Handle(std::chrono::milliseconds(10));
  REQUIRE(f.status.size() >= 2);
  int64_t window_batches = 0;
  int batch_max = 0, batch_p50 = 0;
  for (const policy_status_t& s : f.status) {
    window_batches += s.window_batches;
    batch_max = std::max(batch_max, s.batch_max);
    batch_p50 = std::max(batch_p50, s.batch_p50);
  }
  CHECK(window_batches == 1);  // each heartbeat counts the batches since the previous one
  CHECK(batch_max == 3);
  CHECK(batch_p50 == 3);
  CHECK(f.status.back().batches == 1);
  CHECK(f.status.back().window_batches == 0);
  CHECK(f.status.back().batch_max == 0);
}

TEST_CASE("with several publish lanes a batch's chunks go out from several threads, each once",
          "[policy_node]") {
  PolicyNodeConfig node_config;
  node_config.lcm.publish_lanes = 3;  // memq has one lane: the three threads take it in turn
  Fixture f(SamplerConfig(), node_config);
  std::vector<action_chunk_t> all;
  SubscribeOptions regex;
  regex.regex = true;
  f.transport.Subscribe<action_chunk_t>(
      "SGAD_ACT_.*", [&](const action_chunk_t& m, const MessageInfo&) { all.push_back(m); }, regex);
  constexpr int kClients = 13;
  for (int i = 0; i < kClients; ++i) {
    f.transport.Publish("SGAD_OBS_sim" + std::to_string(i), Obs("sim" + std::to_string(i), 0, 0));
  }
  f.Spin();
  REQUIRE(static_cast<int>(all.size()) == kClients);
  std::set<std::string> clients;
  std::set<int64_t> seqs;
  for (const action_chunk_t& m : all) {
    clients.insert(m.client_id);
    seqs.insert(m.seq);
    CHECK(m.batch_size == kClients);
    CHECK(m.horizon == kH);
  }
  CHECK(static_cast<int>(clients.size()) == kClients);  // one chunk for every client
  REQUIRE(static_cast<int>(seqs.size()) == kClients);  // and consecutive message numbers
  CHECK(*seqs.rbegin() - *seqs.begin() == kClients - 1);
  const ServerStats stats = f.node->stats();
  CHECK(stats.errors == 0);
}

TEST_CASE("the heartbeat is published between batches, not behind the whole queue", "[policy_node]") {
  PolicyNodeConfig node_config;
  node_config.server.max_batch = 1;
  Fixture f(SamplerConfig(), node_config);
  for (int c = 0; c < 50; ++c) {
    const std::string client = "c" + std::to_string(c);
    f.transport.Publish("SGAD_OBS_" + client, Obs(client, 0, 0));
  }
  // One spin takes all 50 observations and serves them one per batch; the heartbeat is
  // due from the start, so it goes out after the first batch with the rest still queued.
  f.node->SpinOnce(std::chrono::milliseconds(0));
  f.transport.Handle(std::chrono::milliseconds(10));
  REQUIRE_FALSE(f.status.empty());
  CHECK(f.status.front().queue_depth > 0);
  CHECK(f.node->stats().chunks_served == 50);
}

}  // namespace sgad
