// sgad-top's tables, fed plain messages with chosen receive times.

#include "clients/top/top_model.h"

#include <string>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

constexpr int64_t kT0 = 1'700'000'000'000'000;  // a receive time, microseconds
constexpr int64_t kSecond = 1'000'000;

PolicyStatus Status(const std::string& id, int64_t seq, int64_t chunks, int64_t batches) {
  PolicyStatus s;
  s.utime = kT0 + seq * kSecond;
  s.seq = seq;
  s.service_id = id;
  s.uptime_us = (seq + 1) * kSecond;
  s.clients = {"sim0", "sim1"};
  s.chunks_served = chunks;
  s.latency_p50_us = 1500;
  s.latency_p99_us = 4200;
  s.queue_depth = 3;
  s.batches = batches;
  s.window_batches = 5;
  s.batch_p50 = 1;
  s.batch_p90 = 2;
  s.batch_max = 2;
  s.stale = 4;
  s.unknown_client = 1;
  return s;
}

Observation Obs(const std::string& client, int64_t episode, int64_t seq, int step, bool held = false) {
  Observation o;
  o.utime = kT0;
  o.seq = seq;
  o.client_id = client;
  o.task = "push_t";
  o.episode_id = episode;
  o.episode_seed = 100 + episode;
  o.step = step;
  o.action_horizon = 8;
  o.held = held;
  return o;
}

ActionChunk Chunk(const std::string& client, int64_t episode, int64_t obs_seq, int obs_step) {
  ActionChunk c;
  c.client_id = client;
  c.episode_id = episode;
  c.obs_seq = obs_seq;
  c.obs_step = obs_step;
  c.horizon = 16;
  c.action_dim = 2;
  c.start_index = 1;
  c.actions.assign(32, 1.0);
  return c;
}

EpisodeEvent Event(const std::string& client, int64_t seq, EpisodeEventKind kind, int64_t episode) {
  EpisodeEvent e;
  e.seq = seq;
  e.kind = kind;
  e.outcome.client_id = client;
  e.outcome.task = "push_t";
  e.outcome.episode_id = episode;
  e.outcome.seed = 100 + episode;
  return e;
}

}  // namespace

TEST_CASE("policy rows: counters, chunk rate between heartbeats, lost heartbeats, a restart", "[top]") {
  TopModel model{TopLimits{}};
  model.OnStatus(Status("policy0", 0, 100, 50), kT0);
  TopSnapshot s = model.Snapshot(kT0 + kSecond / 2);
  REQUIRE(s.policies.size() == 1);
  CHECK(s.policies[0].chunk_rate == -1);  // one heartbeat: no rate yet
  CHECK(s.policies[0].client_count == 2);
  CHECK(s.policies[0].latency_p50_ms == Approx(1.5));
  CHECK(s.policies[0].latency_p99_ms == Approx(4.2));
  CHECK_FALSE(s.policies[0].stale);

  // Heartbeat 2 arrives, 1 was lost: 2 s of uptime, 60 more chunks and 10 more batches.
  model.OnStatus(Status("policy0", 2, 160, 60), kT0 + 2 * kSecond);
  model.OnStatus(Status("policy0", 2, 160, 60), kT0 + 2 * kSecond);  // heard twice
  s = model.Snapshot(kT0 + 2 * kSecond);
  const PolicyRow& p = s.policies[0];
  CHECK(p.chunk_rate == Approx(30.0));
  CHECK(p.batch_rate == Approx(5.0));
  CHECK(p.heartbeats == 2);
  CHECK(p.missed_heartbeats == 1);
  CHECK(p.queue_depth == 3);
  CHECK(p.batch_p90 == 2);
  CHECK(p.rejections == std::vector<NamedCount>{{"malformed", 0}, {"stale", 4}, {"out_of_order", 0},
                                                {"unknown_client", 1}, {"errors", 0}});

  // The service restarts (seq and uptime start over): no rate across the restart.
  model.OnStatus(Status("policy0", 0, 5, 2), kT0 + 3 * kSecond);
  CHECK(model.Snapshot(kT0 + 3 * kSecond).policies[0].chunk_rate == -1);
}

TEST_CASE("simulator rows: step, held steps, and the delay and lateness of each chunk", "[top]") {
  TopModel model{TopLimits{}};
  model.OnEpisode(Event("sim0", 0, EpisodeEventKind::kReset, 0), kT0);
  model.OnEpisode(Event("sim0", 1, EpisodeEventKind::kStart, 0), kT0);
  model.OnObservation(Obs("sim0", 0, 0, 0), "sim0", kT0);
  // Answered before the next observation: delay 0, 2 ms after the observation.
  model.OnChunk(Chunk("sim0", 0, 0, 0), "sim0", kT0 + 2000);
  model.OnObservation(Obs("sim0", 0, 1, 1, /*held=*/false), "sim0", kT0 + 100'000);
  model.OnObservation(Obs("sim0", 0, 2, 2, /*held=*/true), "sim0", kT0 + 200'000);
  model.OnObservation(Obs("sim0", 0, 2, 2, /*held=*/true), "sim0", kT0 + 250'000);  // re-sent
  model.OnObservation(Obs("sim0", 0, 3, 3, /*held=*/true), "sim0", kT0 + 300'000);
  TopSnapshot s = model.Snapshot(kT0 + 300'000);
  REQUIRE(s.simulators.size() == 1);
  CHECK(s.simulators[0].delay == 0);
  CHECK(s.simulators[0].rtt_ms == Approx(2.0));
  CHECK(s.simulators[0].held == 2);  // the re-sent observation is not counted again

  // The answer to step 1 comes when the client is at step 3: two steps late.
  model.OnChunk(Chunk("sim0", 0, 1, 1), "sim0", kT0 + 310'000);
  model.OnChunk(Chunk("sim0", 0, 1, 1), "sim0", kT0 + 320'000);  // answered again: not new
  Observation next = Obs("sim0", 0, 4, 3);  // the client took it at step 3: d = 2
  next.delay_steps = 2;
  model.OnObservation(next, "sim0", kT0 + 320'000);
  s = model.Snapshot(kT0 + 320'000);
  const SimRow& r = s.simulators[0];
  CHECK(r.state == "run");
  CHECK(r.episode == 0);
  CHECK(r.seed == 100);
  CHECK(r.step == 3);
  CHECK(r.action_horizon == 8);
  CHECK(r.delay == 2);
  CHECK(r.delay_max == 2);
  CHECK(r.late == 1);
  CHECK(r.chunks == 2);
  CHECK(r.rtt_ms == Approx(210.0));
  CHECK(r.score == -1);

  // END carries the simulator's own counts, which replace the derived ones.
  EpisodeEvent end = Event("sim0", 2, EpisodeEventKind::kEnd, 0);
  end.outcome.steps = 4;
  end.outcome.held_steps = 3;
  end.outcome.late_chunks = 1;
  end.outcome.chunks_accepted = 2;
  end.outcome.score = 0.75;
  end.outcome.success = true;
  model.OnEpisode(end, kT0 + 400'000);
  model.OnEpisode(end, kT0 + 400'000);  // heard twice: one episode
  s = model.Snapshot(kT0 + 400'000);
  CHECK(s.simulators[0].state == "end");
  CHECK(s.simulators[0].step == 4);
  CHECK(s.simulators[0].held == 3);
  CHECK(s.simulators[0].score == 0.75);
  CHECK(s.simulators[0].success);
  CHECK(s.simulators[0].episodes_ended == 1);

  // The next episode starts with fresh counters and keeps the last score.
  model.OnObservation(Obs("sim0", 1, 5, 0), "sim0", kT0 + 500'000);
  s = model.Snapshot(kT0 + 500'000);
  CHECK(s.simulators[0].episode == 1);
  CHECK(s.simulators[0].held == 0);
  CHECK(s.simulators[0].delay == -1);
  CHECK(s.simulators[0].state == "run");
  CHECK(s.simulators[0].score == 0.75);
}

TEST_CASE("messages that do not fit are ignored and counted, never kept", "[top]") {
  TopModel model{TopLimits{}};
  model.OnObservation(Obs("sim0", 0, 5, 5), "sim0", kT0);
  model.OnObservation(Obs("sim9", 0, 6, 6), "sim0", kT0);  // names another client than its channel
  model.OnObservation(Obs("sim0", 0, 4, 4), "sim0", kT0);  // older than what was heard
  model.OnChunk(Chunk("sim0", 3, 5, 5), "sim0", kT0);      // another episode
  model.OnChunk(Chunk("simX", 0, 5, 5), "simX", kT0);      // a client never heard
  model.OnChunk(Chunk("sim0", 0, 5, 5), "sim1", kT0);      // on another client's channel
  const TopSnapshot s = model.Snapshot(kT0);
  CHECK(s.ignored_messages == 5);
  REQUIRE(s.simulators.size() == 1);
  CHECK(s.simulators[0].step == 5);
  CHECK(s.simulators[0].chunks == 0);
}

TEST_CASE("a restarted simulator (event numbers start over) starts its row over", "[top]") {
  TopModel model{TopLimits{}};
  model.OnEpisode(Event("sim0", 7, EpisodeEventKind::kStart, 3), kT0);
  model.OnObservation(Obs("sim0", 3, 900, 40, true), "sim0", kT0);
  model.OnEpisode(Event("sim0", 0, EpisodeEventKind::kReset, 0), kT0 + kSecond);
  model.OnObservation(Obs("sim0", 0, 0, 0), "sim0", kT0 + kSecond);
  const SimRow r = model.Snapshot(kT0 + kSecond).simulators.at(0);
  CHECK(r.episode == 0);
  CHECK(r.step == 0);
  CHECK(r.held == 0);
}

TEST_CASE("silent entries are marked stale after stale_after_s and dropped after drop_after_s", "[top]") {
  TopLimits limits;
  limits.stale_after_s = 3;
  limits.drop_after_s = 10;
  TopModel model(limits);
  model.OnStatus(Status("policy0", 0, 0, 0), kT0);
  model.OnObservation(Obs("sim0", 0, 0, 0), "sim0", kT0);
  model.OnProcessConfig("sgad-logger", "out.hdf5", "out: out.hdf5\n", kT0);
  TopSnapshot s = model.Snapshot(kT0 + 2 * kSecond);
  CHECK_FALSE(s.policies.at(0).stale);
  CHECK(s.simulators.at(0).state == "run");
  s = model.Snapshot(kT0 + 4 * kSecond);
  CHECK(s.policies.at(0).stale);
  CHECK(s.simulators.at(0).stale);
  CHECK(s.simulators.at(0).state == "stale");
  CHECK(s.others.size() == 1);
  model.Expire(kT0 + 9 * kSecond);
  CHECK(model.policy_count() == 1);
  model.Expire(kT0 + 11 * kSecond);
  CHECK(model.policy_count() == 0);
  CHECK(model.simulator_count() == 0);
  CHECK(model.Snapshot(kT0 + 11 * kSecond).others.empty());
}

TEST_CASE("the tables are bounded: processes beyond the caps are counted only", "[top]") {
  TopLimits limits;
  limits.max_policies = 2;
  limits.max_simulators = 3;
  limits.max_processes = 4;
  TopModel model(limits);
  for (int i = 0; i < 10; ++i) {
    model.OnStatus(Status("policy" + std::to_string(i), 0, 0, 0), kT0);
    const std::string sim = "sim" + std::to_string(i);
    model.OnObservation(Obs(sim, 0, 0, 0), sim, kT0);
    model.OnEpisode(Event(sim, 0, EpisodeEventKind::kStart, 0), kT0);
    model.OnProcessConfig("sgad-logger", std::to_string(i), "{}", kT0);
  }
  const TopSnapshot s = model.Snapshot(kT0);
  CHECK(s.policies.size() == 2);
  CHECK(s.simulators.size() == 3);
  CHECK(s.others.size() == 4);
  CHECK(s.untracked_policy_messages == 8);
  CHECK(s.untracked_sim_messages == 14);
  CHECK(s.ignored_messages == 6);
  CHECK_THROWS_WITH(TopModel(TopLimits{3, 30, 0, 1, 1}), Catch::Contains("max_policies"));
}

TEST_CASE("config announcements give a simulator's clock and a policy's sampler", "[top]") {
  TopModel model{TopLimits{}};
  model.OnStatus(Status("policy0", 0, 0, 0), kT0);
  model.OnObservation(Obs("sim0", 0, 0, 0), "sim0", kT0);
  model.OnProcessConfig("sgad-sim", "sim0", "clock: realtime\ntask: push_t\n", kT0);
  model.OnProcessConfig("sgad-policy", "policy0", "server:\n  sampler:\n    name: selfgad\n", kT0);
  TopSnapshot s = model.Snapshot(kT0);
  CHECK(s.simulators.at(0).clock == "realtime");
  CHECK(s.policies.at(0).sampler == "selfgad");
  // YAML that does not parse, or has another shape, is survived and changes nothing shown.
  model.OnProcessConfig("sgad-sim", "sim0", "clock: [unterminated\n", kT0);
  model.OnProcessConfig("sgad-policy", "policy0", "server: 3\n", kT0);
  model.OnProcessConfig("sgad-sim", "sim1", std::string(10000, '['), kT0);
  s = model.Snapshot(kT0);
  CHECK(s.simulators.at(0).clock == "realtime");
  CHECK(s.policies.at(0).sampler.empty());
}

}  // namespace sgad
