// The message layer both ways: every plain struct survives ToMessage -> LCM bytes ->
// FromMessage unchanged, and each inconsistency is refused with a message naming it.

#include "common/messages/translate.h"

#include <cmath>
#include <chrono>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

Observation SomeObservation() {
  Observation o;
  o.utime = 1700000000000001;
  o.seq = 41;
  o.client_id = "sim3";
  o.task = "push_t";
  o.episode_id = 5;
  o.episode_seed = -9;
  o.step = 12;
  o.sim_utime = 1200000;
  o.obs = {1.5, -2.25, 3.0, 4.0, 5.0};
  o.history = {{1.0, -2.0, 3.0, 4.0, 5.5}, {1.25, -2.0, 3.0, 4.0, 5.25}};
  o.obs_keys = {"keypoint", "agent_pos"};
  o.obs_key_sizes = {3, 2};
  o.reward = 0.125;
  o.success = true;
  o.done = false;
  o.wants_chunk = false;
  o.action_horizon = 3;
  o.delay_steps = 2;
  o.action = {100.0, 200.5};
  o.held = true;
  o.state = {0.0, 1.0, 2.0};
  o.drift_offset = {1.0, 1.0};
  o.drift_velocity = {0.5, -0.5};
  return o;
}

ActionChunk SomeChunk() {
  ActionChunk c;
  c.utime = 17;
  c.seq = 3;
  c.client_id = "sim3";
  c.episode_id = 5;
  c.obs_seq = 41;
  c.obs_step = 12;
  c.horizon = 3;
  c.action_dim = 2;
  c.start_index = 1;
  c.actions = {1, 2, 3, 4, 5, 6};
  c.sampler = {"selfgad", "ddpm", 100, 4, 40.0, 0.0, 0.5, 1};
  c.candidate_distance = {0.5, 0.25, 0.75, 1.0};
  c.chosen_index = 1;
  c.latency_us = 850;
  c.compute_us = 700;
  c.queue_us = 90;
  c.batch_size = 12;
  return c;
}

/// Sends `message` through an in-process LCM transport (ToMessage, encode, decode,
/// FromMessage) and returns what a subscriber got.
template <typename Plain>
Plain ThroughLcm(const Plain& message) {
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  std::vector<Plain> got;
  SubscribeMessages<Plain>(transport, "SGAD_TEST", [&](const Plain& m, const MessageInfo&) { got.push_back(m); });
  REQUIRE(PublishMessage(transport, "SGAD_TEST", message));
  transport.Handle(std::chrono::milliseconds(50));
  REQUIRE(got.size() == 1);
  return got[0];
}

/// Checks that FromMessage refuses `m` with a message naming the client and `what`.
template <typename Msg>
void Refused(const Msg& m, const std::string& what) {
  INFO(what);
  CHECK_THROWS_AS(FromMessage(m), std::invalid_argument);
  CHECK_THROWS_WITH(FromMessage(m), Catch::Contains(what) && Catch::Contains("sim3"));
}

bool Same(const Observation& a, const Observation& b) {
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id && a.task == b.task &&
         a.episode_id == b.episode_id && a.episode_seed == b.episode_seed && a.step == b.step &&
         a.sim_utime == b.sim_utime && a.obs == b.obs && a.obs_keys == b.obs_keys &&
         a.obs_key_sizes == b.obs_key_sizes && a.reward == b.reward && a.success == b.success &&
         a.done == b.done && a.wants_chunk == b.wants_chunk && a.action_horizon == b.action_horizon &&
         a.delay_steps == b.delay_steps && a.action == b.action && a.held == b.held && a.state == b.state &&
         a.drift_offset == b.drift_offset && a.drift_velocity == b.drift_velocity &&
         a.history == b.history;
}

bool Same(const ActionChunk& a, const ActionChunk& b) {
  const SamplerSettings &s = a.sampler, &t = b.sampler;
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id &&
         a.episode_id == b.episode_id && a.obs_seq == b.obs_seq && a.obs_step == b.obs_step &&
         a.horizon == b.horizon && a.action_dim == b.action_dim && a.start_index == b.start_index &&
         a.actions == b.actions && s.name == t.name && s.scheduler == t.scheduler &&
         s.inference_steps == t.inference_steps && s.num_samples == t.num_samples && s.beta == t.beta &&
         s.ema_lambda == t.ema_lambda && s.decay == t.decay && s.action_horizon == t.action_horizon &&
         a.candidate_distance == b.candidate_distance && a.chosen_index == b.chosen_index &&
         a.latency_us == b.latency_us && a.compute_us == b.compute_us &&
         a.queue_us == b.queue_us && a.batch_size == b.batch_size;
}

}  // namespace

TEST_CASE("an observation round-trips with its named keys", "[messages]") {
  const Observation o = SomeObservation();
  const observation_t m = ToMessage(o);
  CHECK(m.obs_dim == 5);
  CHECK(m.num_obs_keys == 2);
  CHECK(m.action_dim == 2);
  CHECK(m.state_dim == 3);
  CHECK(m.drift_dim == 2);
  const Observation back = ThroughLcm(o);
  CHECK(Same(o, back));
  CHECK(back.Keys() == std::vector<std::pair<std::string, int>>{{"keypoint", 3}, {"agent_pos", 2}});

  Observation unnamed = SomeObservation();  // unnamed keys, first step, no drift
  unnamed.obs_keys.clear();
  unnamed.obs_key_sizes.clear();
  unnamed.action.clear();
  unnamed.drift_offset.clear();
  unnamed.drift_velocity.clear();
  CHECK(Same(unnamed, ThroughLcm(unnamed)));
}

TEST_CASE("an observation's history round-trips, and a history row of another size is refused",
          "[messages]") {
  const Observation o = SomeObservation();
  const observation_t m = ToMessage(o);
  CHECK(m.num_history == 2);
  CHECK(Same(o, ThroughLcm(o)));
  observation_t bad = m;
  bad.history[1].pop_back();
  Refused(bad, "obs_dim (history row 1) is 5 but its array has 4 entries");
  bad = m;
  bad.num_history = 3;
  Refused(bad, "num_history is 3 but its array has 2 entries");
  Observation wrong = SomeObservation();
  wrong.history[0].push_back(1.0);
  CHECK_THROWS_WITH(ToMessage(wrong), Catch::Contains("history[0] has 6 entries but obs_dim is 5"));
  wrong = SomeObservation();
  wrong.step = 1;  // two earlier steps cannot precede step 1
  CHECK_THROWS_WITH(ToMessage(wrong), Catch::Contains("2 history entries at step 1"));
}

TEST_CASE("episode acknowledgements round-trip, and negative steps are refused", "[messages]") {
  EpisodeAck a;
  a.utime = 17;
  a.seq = 3;
  a.sender = "logger";
  a.client_id = "sim3";
  a.episode_id = 9;
  a.missing_steps = {0, 4, 7};
  const EpisodeAck back = ThroughLcm(a);
  CHECK(back.utime == 17);
  CHECK(back.seq == 3);
  CHECK(back.sender == "logger");
  CHECK(back.client_id == "sim3");
  CHECK(back.episode_id == 9);
  CHECK(back.missing_steps == a.missing_steps);
  episode_ack_t m = ToMessage(a);
  m.num_missing = 2;
  Refused(m, "num_missing is 2 but its array has 3 entries");
  m = ToMessage(a);
  m.missing_steps[1] = -4;
  Refused(m, "missing step -4 is negative");
  a.missing_steps = {-1};
  CHECK_THROWS_WITH(ToMessage(a), Catch::Contains("missing step -1 is negative"));
}

TEST_CASE("inconsistent observations are refused, naming what is wrong", "[messages]") {
  const observation_t good = ToMessage(SomeObservation());
  observation_t m = good;
  m.obs_key_sizes = {3, 3};
  Refused(m, "obs_key_sizes add up to 6 but obs_dim is 5");
  m = good;
  m.obs_key_sizes = {5, 0};
  Refused(m, "obs key 'agent_pos' has size 0");
  m = good;
  m.obs_keys = {"keypoint", "keypoint"};
  Refused(m, "obs key 'keypoint' appears twice");
  m = good;
  m.obs_keys = {"keypoint", ""};
  Refused(m, "obs_keys[1] is empty");
  m = good;
  m.obs_dim = 4;
  Refused(m, "obs_dim is 4 but its array has 5 entries");
  m = good;
  m.num_obs_keys = 1;
  Refused(m, "num_obs_keys is 1");
  m = good;
  m.obs_key_sizes.pop_back();
  Refused(m, "num_obs_keys is 2 but its array has 1 entries");
  m = good;
  m.action_dim = 3;
  Refused(m, "action_dim is 3");
  m = good;
  m.state_dim = -1;
  Refused(m, "state_dim is -1");
  m = good;
  m.drift_velocity.pop_back();
  Refused(m, "drift_dim is 2 but its array has 1 entries");
  m = good;
  m.action_horizon = -2;
  Refused(m, "action_horizon is -2");
  m = good;
  m.delay_steps = -1;
  Refused(m, "delay_steps is -1, must be in 0..1024");
  m = good;
  m.delay_steps = 1025;
  Refused(m, "delay_steps is 1025, must be in 0..1024");
  m = good;
  m.delay_steps = 1024;
  CHECK(FromMessage(m).delay_steps == 1024);

  Observation o = SomeObservation();  // the same checks guard what is sent
  o.obs_key_sizes = {4, 2};
  CHECK_THROWS_WITH(ToMessage(o), Catch::Contains("obs_key_sizes add up to 6 but obs_dim is 5"));
  o = SomeObservation();
  o.obs_keys.pop_back();
  CHECK_THROWS_WITH(ToMessage(o), Catch::Contains("1 obs_keys but 2 obs_key_sizes"));
  o = SomeObservation();
  o.drift_velocity = {1.0};
  CHECK_THROWS_WITH(ToMessage(o), Catch::Contains("drift_offset has 2 entries, drift_velocity 1"));
}

TEST_CASE("an action chunk round-trips step-major with its sampler settings", "[messages]") {
  const ActionChunk c = SomeChunk();
  const action_chunk_t m = ToMessage(c);
  REQUIRE(m.actions.size() == 3);
  CHECK(m.actions[1] == std::vector<double>{3, 4});
  CHECK(m.num_candidates == 4);
  CHECK(m.sampler.name == "selfgad");
  CHECK(m.sampler.action_horizon == 1);
  const ActionChunk back = ThroughLcm(c);
  CHECK(Same(c, back));
  CHECK(back.action(2, 1) == 6.0);
  CHECK(back.usable() == 2);

  ActionChunk first = SomeChunk();  // an episode's first decision: no prior, no distances
  first.candidate_distance.clear();
  first.chosen_index = -1;
  CHECK(Same(first, ThroughLcm(first)));
}

TEST_CASE("inconsistent action chunks are refused, naming what is wrong", "[messages]") {
  const action_chunk_t good = ToMessage(SomeChunk());
  action_chunk_t m = good;
  m.horizon = 4;
  Refused(m, "horizon is 4 but its array has 3 entries");
  m = good;
  m.actions[2].push_back(7.0);
  Refused(m, "action_dim (row 2) is 2 but its array has 3 entries");
  m = good;
  m.horizon = 0;
  m.actions.clear();
  Refused(m, "horizon is 0, must be >= 1");
  m = good;
  m.action_dim = 0;
  for (auto& row : m.actions) row.clear();
  Refused(m, "action_dim is 0, must be >= 1");
  m = good;
  m.start_index = 3;
  Refused(m, "start_index 3 is outside [0, 3)");
  m = good;
  m.start_index = -1;
  Refused(m, "start_index -1 is outside [0, 3)");
  m = good;
  m.num_candidates = 3;
  Refused(m, "num_candidates is 3 but its array has 4 entries");
  m = good;
  m.chosen_index = 4;
  Refused(m, "chosen_index 4 is outside [-1, 4)");

  ActionChunk c = SomeChunk();
  c.actions.pop_back();
  CHECK_THROWS_WITH(ToMessage(c), Catch::Contains("5 action entries for horizon 3 x action_dim 2"));
}

TEST_CASE("episode events round-trip with one outcome struct", "[messages]") {
  EpisodeEvent e;
  e.utime = 99;
  e.seq = 4;
  e.kind = EpisodeEventKind::kEnd;
  e.outcome = {"sim1", "lift", 7, -3, 400, 0.75, true, 2, 5, 50, 1, 1.5, 3, true};
  const episode_event_t m = ToMessage(e);
  CHECK(m.event == episode_event_t::END);
  CHECK(m.num_steps == 400);
  const EpisodeEvent back = ThroughLcm(e);
  const EpisodeOutcome& o = back.outcome;
  CHECK(back.utime == 99);
  CHECK(back.seq == 4);
  CHECK(back.kind == EpisodeEventKind::kEnd);
  CHECK(o.client_id == "sim1");
  CHECK(o.task == "lift");
  CHECK(o.episode_id == 7);
  CHECK(o.seed == -3);
  CHECK(o.steps == 400);
  CHECK(o.score == 0.75);
  CHECK(o.success);
  CHECK(o.late_chunks == 2);
  CHECK(o.held_steps == 5);
  CHECK(o.chunks_accepted == 50);
  CHECK(o.chunks_refused == 1);
  CHECK(o.delay_steps_mean == 1.5);
  CHECK(o.delay_steps_max == 3);
  CHECK(o.diverged);
  for (EpisodeEventKind k : {EpisodeEventKind::kReset, EpisodeEventKind::kStart}) {
    e.kind = k;
    CHECK(FromMessage(ToMessage(e)).kind == k);
  }

  episode_event_t bad = m;
  bad.event = 7;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("event 7 is not RESET (0), START (1) or END (2)"));
  bad = m;
  bad.held_steps = -1;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("held_steps is -1, must be >= 0"));
  bad = m;
  bad.chunks_refused = -4;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("chunks_refused is -4"));
  bad = m;
  bad.delay_steps_max = 1025;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("delay_steps_max is 1025, outside [0, 1024]"));
  bad = m;
  bad.delay_steps_mean = 3.5;  // above the largest
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("delay_steps_mean is 3.5, outside [0, delay_steps_max 3]"));
  bad.delay_steps_mean = std::nan("");
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("delay_steps_mean is nan"));
  e.outcome.steps = -1;
  CHECK_THROWS_WITH(ToMessage(e), Catch::Contains("num_steps is -1"));
}

TEST_CASE("sim commands round-trip, and bad ones are refused", "[messages]") {
  SimCommand c;
  c.utime = 5;
  c.seq = 6;
  c.client_id = "*";
  c.kind = SimCommandKind::kReset;
  c.seed = 123456789012345;
  c.overrides = {"task_config.horizon=4", "clock=lockstep"};
  const sim_command_t m = ToMessage(c);
  CHECK(m.command == sim_command_t::RESET);
  CHECK(m.num_overrides == 2);
  const SimCommand back = ThroughLcm(c);
  CHECK(back.utime == 5);
  CHECK(back.seq == 6);
  CHECK(back.client_id == "*");
  CHECK(back.kind == SimCommandKind::kReset);
  CHECK(back.seed == 123456789012345);
  CHECK(back.overrides == c.overrides);
  c.kind = SimCommandKind::kShutdown;
  CHECK(FromMessage(ToMessage(c)).kind == SimCommandKind::kShutdown);

  sim_command_t bad = m;
  bad.command = 2;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("command 2 is not RESET (0) or SHUTDOWN (1)"));
  bad = m;
  bad.num_overrides = 3;
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("num_overrides is 3 but its array has 2 entries"));
  bad = m;
  bad.client_id.clear();
  CHECK_THROWS_WITH(FromMessage(bad), Catch::Contains("client_id is empty"));
  c.client_id.clear();
  CHECK_THROWS_WITH(ToMessage(c), Catch::Contains("client_id is empty"));
}

TEST_CASE("subscribers never see an inconsistent message", "[messages]") {
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  std::vector<Observation> got;
  std::vector<std::string> reasons;
  const SubscriptionId counted = SubscribeMessages<Observation>(
      transport, "SGAD_OBS_sim3", [&](const Observation& o, const MessageInfo&) { got.push_back(o); });
  SubscribeMessages<Observation>(
      transport, "SGAD_OBS_sim3", [&](const Observation& o, const MessageInfo&) { got.push_back(o); }, {},
      [&](const std::string& reason, const MessageInfo&) { reasons.push_back(reason); });
  CHECK(PublishMessage(transport, "SGAD_OBS_sim3", SomeObservation()));
  observation_t bad = ToMessage(SomeObservation());
  bad.obs_key_sizes = {1, 1};
  transport.Publish("SGAD_OBS_sim3", bad);
  transport.Handle(std::chrono::milliseconds(50));
  REQUIRE(got.size() == 2);  // the good one, once per subscription
  CHECK(Same(got[0], SomeObservation()));
  // Without an invalid-message handler it counts as a decode error, with its reason.
  CHECK(transport.stats(counted).decode_errors == 1);
  CHECK_THAT(transport.stats(counted).last_error, Catch::Contains("obs_key_sizes add up to 2"));
  REQUIRE(reasons.size() == 1);
  CHECK_THAT(reasons[0], Catch::Contains("obs_key_sizes add up to 2 but obs_dim is 5"));

  Observation inconsistent = SomeObservation();
  inconsistent.obs_key_sizes = {1, 1};
  CHECK_THROWS_AS(PublishMessage(transport, "SGAD_OBS_sim3", inconsistent), std::invalid_argument);
}

}  // namespace sgad
