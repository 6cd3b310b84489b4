#include "service/server/policy_server.h"

#include <limits>

#include <catch2/catch.hpp>

#include "tests/support/test_policies.h"

namespace sgad {
namespace {

constexpr int kA = 2, kH = 8, kTo = 2, kO = 3;
constexpr int64_t kNow = 1'700'000'000'000'000;

Policy MakePolicy() { return testing::ServedTestPolicy(); }

ObservationInput Obs(const std::string& client, int64_t episode, int step, int64_t seq,
                     bool wants = true, double value = 0.1) {
  ObservationInput o;
  o.client_id = client;
  o.episode_id = episode;
  o.step = step;
  o.seq = seq;
  o.utime = kNow;
  o.obs = {value, 0.2 * step, -0.3};
  o.wants_chunk = wants;
  o.action_horizon = 4;
  return o;
}

ServerConfig Config(const std::string& sampler = "random") {
  ServerConfig c;
  c.sampler.name = sampler;
  c.seed = 42;
  return c;
}

}  // namespace

TEST_CASE("an observation that wants a chunk is answered by one", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  CHECK(s.Submit(Obs("sim0", 0, 0, 0), kNow) == Rejection::kNone);
  CHECK(s.pending() == 1);
  const std::vector<ChunkOutput> out = s.Serve(kNow + 10);
  REQUIRE(out.size() == 1);
  CHECK(out[0].client_id == "sim0");
  CHECK(out[0].obs_seq == 0);
  CHECK(out[0].obs_step == 0);
  CHECK(out[0].start_index == kTo - 1);
  CHECK(out[0].result.chunk.rows() == kA);
  CHECK(out[0].result.chunk.cols() == kH);
  CHECK(out[0].latency_us >= 10);
  CHECK(s.pending() == 0);
  CHECK(s.stats().chunks_served == 1);
  // Observations that want no chunk only extend the history.
  CHECK(s.Submit(Obs("sim0", 0, 1, 1, false), kNow) == Rejection::kNone);
  CHECK(s.pending() == 0);
}

TEST_CASE("the first decision of an episode pads the history with its first observation",
          "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  const ObservationInput o = Obs("sim0", 3, 0, 0);
  s.Submit(o, kNow);
  const ChunkOutput out = s.Serve(kNow).at(0);
  Eigen::MatrixXd history(kO, kTo);
  history.col(0) = Eigen::Map<const Eigen::VectorXd>(o.obs.data(), kO);
  history.col(1) = history.col(0);
  const Sampler direct(Config().sampler, p);
  const SamplerResult expected =
      direct.Decide({SamplerRequest{history, nullptr, PolicyServer::DecisionSeed(42, 0, 0)}})
          .at(0);
  CHECK(out.result.chunk == expected.chunk);
}

TEST_CASE("bad observations are refused and counted by reason", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config();
  config.clients = {"sim0", "sim1"};
  config.max_obs_age_s = 0.5;
  PolicyServer s(config, p);
  ObservationInput short_obs = Obs("sim0", 0, 0, 0);
  short_obs.obs.pop_back();
  CHECK(s.Submit(short_obs, kNow) == Rejection::kMalformed);
  ObservationInput nan = Obs("sim0", 0, 0, 1);
  nan.obs[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK(s.Submit(nan, kNow) == Rejection::kMalformed);
  ObservationInput inf = Obs("sim0", 0, 0, 2);
  inf.obs[0] = std::numeric_limits<double>::infinity();
  CHECK(s.Submit(inf, kNow) == Rejection::kMalformed);
  CHECK(s.Submit(Obs("stranger", 0, 0, 0), kNow) == Rejection::kUnknownClient);
  ObservationInput old = Obs("sim0", 0, 0, 3);
  old.utime = kNow - 600'000;
  CHECK(s.Submit(old, kNow) == Rejection::kStale);
  CHECK(s.Submit(Obs("sim0", 0, 0, 10), kNow) == Rejection::kNone);
  CHECK(s.Submit(Obs("sim0", 0, 1, 9), kNow) == Rejection::kOutOfOrder);   // seq went back
  CHECK(s.Submit(Obs("sim0", 0, 0, 11), kNow) == Rejection::kOutOfOrder);  // step went back
  CHECK(s.Submit(Obs("sim0", 0, 1, 12), kNow) == Rejection::kNone);
  const ServerStats st = s.stats();
  CHECK(st.malformed == 3);
  CHECK(st.unknown_client == 1);
  CHECK(st.stale == 1);
  CHECK(st.out_of_order == 2);
  CHECK(st.clients == std::vector<std::string>{"sim0"});
}

TEST_CASE("requests that arrive together are served as one batch", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config("coherence");
  config.sampler.num_samples = 4;
  config.max_batch = 2;
  PolicyServer s(config, p);
  s.Submit(Obs("a", 0, 0, 0), kNow);
  s.Submit(Obs("b", 0, 0, 0), kNow);
  s.Submit(Obs("c", 0, 0, 0), kNow);
  const std::vector<ChunkOutput> first = s.Serve(kNow);
  REQUIRE(first.size() == 2);
  CHECK(first[0].client_id == "a");
  CHECK(first[1].client_id == "b");
  CHECK(first[0].result.num_candidates == 4);
  CHECK(s.Serve(kNow).size() == 1);
  CHECK(s.stats().clients.size() == 3);
}

TEST_CASE("priors follow each client, and a new episode forgets them", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config("coherence"), p);
  s.Submit(Obs("sim0", 0, 0, 0), kNow);
  CHECK(s.Serve(kNow).at(0).result.prior_distances.empty());
  for (int step = 1; step < 4; ++step) s.Submit(Obs("sim0", 0, step, step, false), kNow);
  s.Submit(Obs("sim0", 0, 4, 4), kNow);
  CHECK_FALSE(s.Serve(kNow).at(0).result.prior_distances.empty());
  s.Submit(Obs("sim1", 0, 0, 0), kNow);  // another client has no prior yet
  CHECK(s.Serve(kNow).at(0).result.prior_distances.empty());
  s.Submit(Obs("sim0", 1, 0, 5), kNow);  // episode 1 of sim0
  CHECK(s.Serve(kNow).at(0).result.prior_distances.empty());
}

TEST_CASE("a client's queued requests are answered one per batch, in order", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config("coherence"), p);
  s.Submit(Obs("a", 0, 0, 0), kNow);
  s.Submit(Obs("a", 0, 4, 1), kNow);  // before the first was served
  s.Submit(Obs("b", 0, 0, 0), kNow);
  const std::vector<ChunkOutput> first = s.Serve(kNow);
  REQUIRE(first.size() == 2);
  CHECK(first[0].client_id == "a");
  CHECK(first[0].obs_step == 0);
  CHECK(first[1].client_id == "b");
  const std::vector<ChunkOutput> second = s.Serve(kNow);
  REQUIRE(second.size() == 1);
  CHECK(second[0].obs_step == 4);
  CHECK_FALSE(second[0].result.prior_distances.empty());  // the first answer is its prior
}

TEST_CASE("a restarted simulator starts a new session", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  for (int i = 0; i < 5; ++i) CHECK(s.Submit(Obs("sim0", 2, i, i), kNow) == Rejection::kNone);
  CHECK(s.Submit(Obs("sim0", 0, 0, 0), kNow) == Rejection::kNone);
  CHECK(s.stats().out_of_order == 0);
}

TEST_CASE("observation keys are taken by name, so a task that observes more fits", "[server]") {
  testing::SmallPolicySpec spec;
  spec.obs_dim = kO;
  spec.obs_keys = {"pos", "vel"};  // 2 + 1 values
  spec.seed = 5;
  const Policy p = testing::SmallUntrainedPolicy(spec);
  auto serve = [&](ObservationInput o) {
    PolicyServer s(Config(), p);
    REQUIRE(s.Submit(o, kNow) == Rejection::kNone);
    return s.Serve(kNow).at(0).result.chunk;
  };
  ObservationInput plain = Obs("sim0", 0, 0, 0);  // {0.1, 0, -0.3}: pos = (0.1, 0), vel = -0.3
  const Eigen::MatrixXd expected = serve(plain);
  // The same values named, in another order, with an extra key the policy does not use.
  ObservationInput named = plain;
  named.obs = {-0.3, 7.0, 7.0, 0.1, 0.0};
  named.obs_keys = {"vel", "goal", "pos"};
  named.obs_key_sizes = {1, 2, 2};
  CHECK(serve(named) == expected);
  // A missing key, or sizes that do not fit the vector, are malformed.
  PolicyServer s(Config(), p);
  ObservationInput missing = named;
  missing.obs_keys = {"vel", "goal", "position"};
  CHECK(s.Submit(missing, kNow) == Rejection::kMalformed);
  ObservationInput overlong = named;
  overlong.obs_key_sizes = {1, 2, 3};
  CHECK(s.Submit(overlong, kNow) == Rejection::kMalformed);
  CHECK(s.stats().malformed == 2);
}

TEST_CASE("an episode's chunks depend on its seed, not on its client or batch", "[server]") {
  const Policy p = MakePolicy();
  // Serves the episode of seed 7 as client `id`, with `others` more clients (other seeds
  // and observations) in the same batches.
  auto run = [&](const std::string& id, int others) {
    PolicyServer s(Config("selfgad"), p);
    std::vector<Eigen::MatrixXd> chunks;
    for (int step = 0; step < 12; ++step) {
      ObservationInput o = Obs(id, 0, step, step, step % 4 == 0);
      o.episode_seed = 7;
      s.Submit(o, kNow);
      for (int k = 0; k < others; ++k) {
        ObservationInput other = Obs("other" + std::to_string(k), 3, step, step, step % 4 == 0, -0.5 * k);
        other.episode_seed = 100 + k;
        s.Submit(other, kNow);
      }
      for (const ChunkOutput& out : s.Serve(kNow)) {
        if (out.client_id == id) chunks.push_back(out.result.chunk);
      }
    }
    return chunks;
  };
  const std::vector<Eigen::MatrixXd> alone = run("sim0", 0), shared = run("simB", 3);
  REQUIRE(alone.size() == 3);
  REQUIRE(shared.size() == alone.size());
  for (size_t i = 0; i < alone.size(); ++i) CHECK(shared[i] == alone[i]);
}

TEST_CASE("replaying an observation stream gives the same chunks", "[server]") {
  const Policy p = MakePolicy();
  auto run = [&] {
    PolicyServer s(Config("selfgad"), p);
    std::vector<Eigen::MatrixXd> chunks;
    for (int step = 0; step < 12; ++step) {
      for (const std::string client : {"a", "b"}) {
        s.Submit(Obs(client, 0, step, step, step % 4 == 0, client == "a" ? 0.1 : -0.4), kNow);
      }
      for (const ChunkOutput& o : s.Serve(kNow)) chunks.push_back(o.result.chunk);
    }
    return chunks;
  };
  const std::vector<Eigen::MatrixXd> x = run(), y = run();
  REQUIRE(x.size() == 6);
  for (size_t i = 0; i < x.size(); ++i) CHECK(x[i] == y[i]);
  CHECK(PolicyServer::DecisionSeed(1, 0, 0) != PolicyServer::DecisionSeed(2, 0, 0));
  CHECK(PolicyServer::DecisionSeed(1, 0, 0) != PolicyServer::DecisionSeed(1, 1, 0));
  CHECK(PolicyServer::DecisionSeed(1, 0, 0) != PolicyServer::DecisionSeed(1, 0, 4));
}

}  // namespace sgad

namespace sgad {

TEST_CASE("a retransmitted observation is a duplicate, answered from the last chunk",
          "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  s.Submit(Obs("sim0", 0, 0, 0), kNow);
  CHECK(s.LastAnswer("sim0", 0) == nullptr);
  const ChunkOutput first = s.Serve(kNow).at(0);
  CHECK(s.Submit(Obs("sim0", 0, 0, 0), kNow) == Rejection::kDuplicate);
  CHECK(s.pending() == 0);
  const ChunkOutput* again = s.LastAnswer("sim0", 0);
  REQUIRE(again != nullptr);
  CHECK(again->result.chunk == first.result.chunk);
  CHECK(s.stats().out_of_order == 0);
  CHECK(s.LastAnswer("sim0", 1) == nullptr);
}

}  // namespace sgad

namespace sgad {

TEST_CASE("the prior is aligned with the h the observation says was executed", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config("selfgad");
  for (int h : {1, 3, 7}) {
    PolicyServer s(config, p);
    ObservationInput first = Obs("sim0", 0, 0, 0);
    first.action_horizon = h;
    REQUIRE(s.Submit(first, kNow) == Rejection::kNone);
    const ChunkOutput a = s.Serve(kNow).at(0);
    CHECK(a.action_horizon == h);
    ObservationInput next = Obs("sim0", 0, 4, 1);  // the step gap (4) is not what counts
    next.action_horizon = h;
    REQUIRE(s.Submit(next, kNow) == Rejection::kNone);
    const ChunkOutput b = s.Serve(kNow).at(0);
    CHECK(b.action_horizon == h);

    // The same decision made by the sampler itself, with the prior executed h steps.
    Sampler sampler(config.sampler, p);
    ClientState state;
    state.Accept(a.result.chunk, h);
    Eigen::MatrixXd history(kO, kTo);
    history.col(0) = Eigen::Vector3d(first.obs[0], first.obs[1], first.obs[2]);
    history.col(1) = Eigen::Vector3d(next.obs[0], next.obs[1], next.obs[2]);
    const SamplerResult direct = sampler.Decide({SamplerRequest{
        history, &state, PolicyServer::DecisionSeed(static_cast<uint64_t>(config.seed), 0, 4)}})
                                     .at(0);
    INFO("h = " << h);
    CHECK(b.result.chunk == direct.chunk);
  }
  CHECK(PolicyServer(config, p).max_action_horizon() == kH - kTo + 1);
}

TEST_CASE("an action horizon outside 1..H-To+1 is refused as its own reason", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  for (int h : {0, -1, kH - kTo + 2}) {
    ObservationInput o = Obs("sim0", 0, 0, 0);
    o.action_horizon = h;
    CHECK(s.Submit(o, kNow) == Rejection::kBadActionHorizon);
  }
  CHECK(s.pending() == 0);
  const ServerStats st = s.stats();
  CHECK(st.bad_action_horizon == 3);
  CHECK(st.malformed == 3);
  CHECK(std::string(RejectionName(Rejection::kBadActionHorizon)).find("action_horizon") !=
        std::string::npos);
}

TEST_CASE("decisions still queued when the next episode starts are all answered", "[server]") {
  const Policy p = MakePolicy();
  // The stream of two episodes, as a replay at full speed delivers it: every observation
  // arrives before any decision is served.
  std::vector<ObservationInput> stream;
  int64_t seq = 0;
  for (int64_t episode = 0; episode < 2; ++episode) {
    for (int step = 0; step < 12; ++step) {
      ObservationInput o = Obs("sim0", episode, step, seq++, step % 4 == 0, 0.1 + 0.2 * episode);
      o.episode_seed = 100 + episode;
      stream.push_back(o);
    }
  }
  auto chunks = [&](bool all_at_once) {
    PolicyServer s(Config("selfgad"), p);
    std::vector<ChunkOutput> out;
    for (const ObservationInput& o : stream) {
      REQUIRE(s.Submit(o, kNow) == Rejection::kNone);
      if (!all_at_once) {
        for (ChunkOutput& c : s.Serve(kNow)) out.push_back(std::move(c));
      }
    }
    while (s.pending() > 0) {
      for (ChunkOutput& c : s.Serve(kNow)) out.push_back(std::move(c));
    }
    return out;
  };
  const std::vector<ChunkOutput> lockstep = chunks(false), replayed = chunks(true);
  REQUIRE(lockstep.size() == 6);
  REQUIRE(replayed.size() == lockstep.size());
  for (size_t i = 0; i < lockstep.size(); ++i) {
    INFO("decision " << i);
    CHECK(replayed[i].episode_id == lockstep[i].episode_id);
    CHECK(replayed[i].obs_seq == lockstep[i].obs_seq);
    CHECK(replayed[i].result.chunk == lockstep[i].result.chunk);
    // Each episode's first decision has no prior; the others have one.
    CHECK(replayed[i].result.prior_distances.empty() == (replayed[i].obs_step == 0));
  }
}

}  // namespace sgad

namespace sgad {

TEST_CASE("a batch waits for the clients answered together, within the gather limits", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config();
  config.gather_max_us = 3000;
  config.gather_gap_us = 1000;
  config.max_obs_age_s = 0;  // the clock below runs past the staleness limit
  PolicyServer s(config, p);
  // Nobody answered yet: nothing to wait for.
  s.Submit(Obs("a", 0, 0, 0), kNow);
  s.Submit(Obs("b", 0, 0, 0), kNow);
  CHECK(s.expected(kNow) == 0);
  CHECK(s.ReadyToServe(kNow));
  const std::vector<ChunkOutput> first = s.Serve(kNow);
  REQUIRE(first.size() == 2);
  CHECK(first[0].batch_size == 2);
  CHECK(first[0].queue_us == 0);
  CHECK(first[0].compute_us > 0);
  CHECK(first[0].latency_us == first[0].compute_us);
  const int64_t done0 = kNow + first[0].latency_us;
  CHECK(s.expected(done0) == 2);
  CHECK_FALSE(s.ReadyToServe(done0));  // nothing pending

  // a asks again: b, answered with it, is expected, until the gap passes.
  const int64_t t1 = done0 + 500;
  s.Submit(Obs("a", 0, 4, 1), t1);
  CHECK(s.expected(t1) == 1);
  CHECK_FALSE(s.ReadyToServe(t1));
  CHECK(s.GatherDeadline() == t1 + 1000);
  CHECK_FALSE(s.ReadyToServe(t1 + 999));
  CHECK(s.ReadyToServe(t1 + 1000));
  // b asks within the gap: the batch is complete at once.
  s.Submit(Obs("b", 0, 4, 1), t1 + 900);  // b took 1400 us to ask again
  CHECK(s.expected(t1 + 900) == 0);
  CHECK(s.ReadyToServe(t1 + 900));
  const std::vector<ChunkOutput> second = s.Serve(t1 + 950);
  REQUIRE(second.size() == 2);
  CHECK(second[0].queue_us == 950);
  CHECK(second[1].queue_us == 50);
  CHECK(second[0].batch_size == 2);
  const int64_t done1 = t1 + 950 + second[0].compute_us;

  // Arrivals that keep coming within the gap wait at most gather_max_us for the oldest;
  // b is expected within twice its last time to ask again plus the gap (3800 us).
  const int64_t t2 = done1 + 200;
  s.Submit(Obs("a", 0, 8, 2), t2);
  s.Submit(Obs("c", 0, 0, 0), t2 + 900);
  s.Submit(Obs("d", 0, 0, 0), t2 + 1800);
  s.Submit(Obs("e", 0, 0, 0), t2 + 2700);
  CHECK(s.expected(t2 + 2700) == 1);  // b
  CHECK(s.GatherDeadline() == t2 + 3000);
  CHECK_FALSE(s.ReadyToServe(t2 + 2999));
  CHECK(s.ReadyToServe(t2 + 3000));
  CHECK(s.expected(done1 + 3799) == 1);
  CHECK(s.expected(done1 + 3800) == 0);
  const std::vector<ChunkOutput> third = s.Serve(t2 + 3000);
  REQUIRE(third.size() == 4);
  const int64_t done2 = t2 + 3000 + third[0].compute_us;

  // Clients that stop asking are soon no longer waited for: a within 2 x 200 + 1000 us,
  // the new ones within gather_max_us.
  CHECK(s.expected(done2 + 1399) == 4);
  CHECK(s.expected(done2 + 1400) == 3);
  CHECK(s.expected(done2 + 3000) == 0);
  const int64_t t3 = done2 + 3000;
  REQUIRE(s.Submit(Obs("a", 0, 12, 3), t3) == Rejection::kNone);
  CHECK(s.ReadyToServe(t3));
  s.Serve(t3);

  const ServerStats st = s.stats();
  CHECK(st.batches == 4);
  CHECK(st.batch_sizes.batches == 4);
  CHECK(st.batch_sizes.max == 4);
  CHECK(st.batch_sizes.p50 == 2);
  CHECK(st.batch_sizes.mean == Approx(9.0 / 4));
  s.RestartBatchWindow();
  CHECK(s.stats().batch_sizes.batches == 0);
  CHECK(s.stats().batch_sizes.max == 0);
  CHECK(s.stats().batches == 4);
}

TEST_CASE("max_batch waiting clients, or gather_max_us 0, start a batch at once", "[server]") {
  const Policy p = MakePolicy();
  for (const bool no_gather : {false, true}) {
    ServerConfig config = Config();
    config.max_batch = no_gather ? 8 : 2;
    if (no_gather) config.gather_max_us = 0;
    PolicyServer s(config, p);
    for (const std::string c : {"a", "b", "c"}) s.Submit(Obs(c, 0, 0, 0), kNow);
    s.Serve(kNow);
    if (!no_gather) s.Serve(kNow);  // c
    s.Submit(Obs("a", 0, 4, 1), kNow + 10);
    CHECK(s.expected(kNow + 10) == 2);
    CHECK(s.ReadyToServe(kNow + 10) == no_gather);
    s.Submit(Obs("b", 0, 4, 1), kNow + 20);
    CHECK(s.ReadyToServe(kNow + 20));  // two waiting: max_batch 2, or no gathering
  }
}

TEST_CASE("client state is capped and expires after the idle timeout", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config();
  config.max_clients = 3;
  config.client_idle_s = 10;
  config.max_obs_age_s = 0;
  PolicyServer s(config, p);
  for (int i = 0; i < 3; ++i) {
    CHECK(s.Submit(Obs("c" + std::to_string(i), 0, 0, 0, false), kNow) == Rejection::kNone);
  }
  // A fourth client while three have state: refused, counted (also as not served).
  CHECK(s.Submit(Obs("c3", 0, 0, 0, false), kNow + 1'000'000) == Rejection::kOverCapacity);
  CHECK(s.stats().over_capacity == 1);
  CHECK(s.stats().unknown_client == 1);
  CHECK(s.stats().clients.size() == 3);
  // Known clients go on being served at the cap.
  CHECK(s.Submit(Obs("c0", 0, 1, 1, true), kNow + 5'000'000) == Rejection::kNone);
  CHECK(s.Serve(kNow + 5'000'000).size() == 1);
  // 11 s later c1 and c2 are idle (c0 was seen 6 s ago): a new client takes a freed place.
  CHECK(s.Submit(Obs("c3", 0, 0, 0, false), kNow + 11'000'000) == Rejection::kNone);
  CHECK(s.stats().expired_clients == 2);
  CHECK(s.stats().clients == std::vector<std::string>{"c0", "c3"});
  // A client with a decision queued is never expired.
  CHECK(s.Submit(Obs("c0", 0, 2, 2, true), kNow + 12'000'000) == Rejection::kNone);
  s.ExpireIdleClients(kNow + 100'000'000);
  CHECK(s.stats().clients == std::vector<std::string>{"c0"});
  CHECK(s.Serve(kNow + 100'000'000).size() == 1);
  s.ExpireIdleClients(kNow + 100'000'000);
  CHECK(s.stats().clients.empty());
  // An expired client that comes back starts afresh.
  CHECK(s.Submit(Obs("c1", 0, 5, 9, false), kNow + 100'000'000) == Rejection::kNone);
}

TEST_CASE("100k distinct client ids leave at most max_clients with state", "[server]") {
  const Policy p = MakePolicy();
  ServerConfig config = Config();
  config.max_obs_age_s = 0;
  PolicyServer s(config, p);
  int64_t refused = 0;
  for (int i = 0; i < 100000; ++i) {
    if (s.Submit(Obs("id" + std::to_string(i), 0, 0, 0, false), kNow) == Rejection::kOverCapacity) ++refused;
  }
  CHECK(s.stats().clients.size() == static_cast<size_t>(config.max_clients));
  CHECK(refused == 100000 - config.max_clients);
}

}  // namespace sgad

namespace sgad {

// Loss: the history an observation carries decides the chunk, not the arrivals. A
// server that missed the steps between two decisions answers the same chunk as one that
// saw every step, and the same as the arrivals give without loss.
TEST_CASE("a decision built from the carried history does not depend on what arrived", "[server]") {
  const Policy p = MakePolicy();
  auto with_history = [](ObservationInput o, const std::vector<ObservationInput>& before) {
    for (const ObservationInput& b : before) o.history.push_back(b.obs);
    return o;
  };
  std::vector<ObservationInput> steps;
  for (int step = 0; step <= 4; ++step) {
    steps.push_back(Obs("sim0", 0, step, step, step == 0 || step == 4, 0.1 + 0.01 * step));
  }
  // The sender carries up to 4 earlier steps, oldest first.
  std::vector<ObservationInput> carried;
  for (int step = 0; step <= 4; ++step) {
    std::vector<ObservationInput> before(steps.begin() + std::max(0, step - 4), steps.begin() + step);
    carried.push_back(with_history(steps[static_cast<size_t>(step)], before));
  }
  const auto run = [&](const std::vector<ObservationInput>& stream) {
    PolicyServer s(Config("selfgad"), p);
    std::vector<Eigen::MatrixXd> chunks;
    for (const ObservationInput& o : stream) {
      REQUIRE(s.Submit(o, kNow) == Rejection::kNone);
      for (const ChunkOutput& c : s.Serve(kNow)) chunks.push_back(c.result.chunk);
    }
    return chunks;
  };
  const std::vector<Eigen::MatrixXd> lossless_arrivals = run(steps);  // no history carried
  {  // Decisions built from arrivals are counted; the first decision of an episode needs none.
    PolicyServer counted(Config("selfgad"), p);
    for (const ObservationInput& o : steps) REQUIRE(counted.Submit(o, kNow) == Rejection::kNone);
    CHECK(counted.stats().history_from_arrivals == 1);  // step 4's decision
    PolicyServer carrying(Config("selfgad"), p);
    for (const ObservationInput& o : carried) REQUIRE(carrying.Submit(o, kNow) == Rejection::kNone);
    CHECK(carrying.stats().history_from_arrivals == 0);
  }
  const std::vector<Eigen::MatrixXd> all = run(carried);
  const std::vector<Eigen::MatrixXd> lossy = run({carried[0], carried[2], carried[4]});  // 1 and 3 lost
  const std::vector<Eigen::MatrixXd> arrivals_lossy = run({steps[0], steps[2], steps[4]});
  REQUIRE(all.size() == 2);
  CHECK(all == lossless_arrivals);  // bit-identical to the arrivals without loss
  CHECK(lossy == all);
  CHECK(arrivals_lossy.at(1) != all.at(1));  // without the history, loss changes the chunk
}

TEST_CASE("a carried history with a bad entry is malformed", "[server]") {
  const Policy p = MakePolicy();
  PolicyServer s(Config(), p);
  ObservationInput o = Obs("sim0", 0, 3, 3);
  o.history = {{0.1, 0.2, std::numeric_limits<double>::quiet_NaN()}};
  CHECK(s.Submit(o, kNow) == Rejection::kMalformed);
  o.history = {{0.1, 0.2}};
  CHECK(s.Submit(o, kNow) == Rejection::kMalformed);
  CHECK(s.stats().malformed == 2);
}

TEST_CASE("server threads split large batches by requests and small ones by the policy's columns",
          "[server]") {
  // Coherence with 16 candidates: one client's batch is too small to split by requests, so
  // the policy splits its 16 columns over server.threads threads of its own pool; nine
  // clients' batch is split by requests, and each share's policy evaluation stays on the
  // share's thread. Chunks are bitwise those of one thread either way.
  const Policy p = MakePolicy();
  const auto run = [&](int clients, int threads, int64_t* parallel) {
    ServerConfig c = Config("coherence");
    c.sampler.num_samples = 16;
    c.threads = threads;
    PolicyServer s(c, p);
    const int64_t before = p.parallel_evaluations();
    std::vector<Eigen::MatrixXd> chunks;
    for (int step = 0; step < 8; ++step) {
      for (int k = 0; k < clients; ++k) {
        ObservationInput o = Obs("sim" + std::to_string(k), 0, step, step, step % 4 == 0, 0.1 * k);
        o.episode_seed = 30 + k;
        REQUIRE(s.Submit(o, kNow) == Rejection::kNone);
      }
      while (s.pending() > 0) {
        for (const ChunkOutput& out : s.Serve(kNow)) chunks.push_back(out.result.chunk);
      }
    }
    *parallel = p.parallel_evaluations() - before;
    return chunks;
  };
  int64_t parallel = -1;
  const std::vector<Eigen::MatrixXd> one_client_1 = run(1, 1, &parallel);
  CHECK(parallel == 0);
  const std::vector<Eigen::MatrixXd> one_client_2 = run(1, 2, &parallel);
  CHECK(parallel == 2 * p.scheduler().evaluations());  // both decisions on the policy's pool
  const std::vector<Eigen::MatrixXd> nine_clients_1 = run(9, 1, &parallel);
  CHECK(parallel == 0);
  const std::vector<Eigen::MatrixXd> nine_clients_2 = run(9, 2, &parallel);
  CHECK(parallel == 0);  // split by requests: each share computes its own columns
  REQUIRE(one_client_1.size() == 2);
  REQUIRE(nine_clients_1.size() == 18);
  CHECK(one_client_2 == one_client_1);
  CHECK(nine_clients_2 == nine_clients_1);
}

}  // namespace sgad
