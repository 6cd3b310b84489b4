// The simulator node over memq://, answered by a scripted responder in the same process.

#include "simulator/lcm/sim_node.h"

#include "common/messages/translate.h"

#include <functional>
#include <limits>

#include <catch2/catch.hpp>

#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/process_config_t.hpp"
#include "sgad/sim_command_t.hpp"

namespace sgad {
namespace {

constexpr int kH = 16;

/// A chunk answering observation `m` whose every action is `action`.
action_chunk_t ChunkFor(const observation_t& m, const std::vector<double>& action, int64_t seq) {
  action_chunk_t c;
  c.utime = NowUtime();
  c.seq = seq;
  c.client_id = m.client_id;
  c.episode_id = m.episode_id;
  c.obs_seq = m.seq;
  c.obs_step = m.step;
  c.horizon = kH;
  c.action_dim = static_cast<int32_t>(action.size());
  c.start_index = 1;
  c.actions.assign(kH, action);
  c.num_candidates = 0;
  c.chosen_index = -1;
  c.latency_us = 0;
  return c;
}

/// Answers observations that want a chunk with a chunk of constant actions (the
/// observation's agent position for PushT: stay put), except those it is told to skip.
struct Responder {
  Responder(Transport& t, int skip_every = 0) : transport(t), skip(skip_every) {
    transport.Subscribe<observation_t>("SGAD_OBS_sim0", [this](const observation_t& m, const MessageInfo&) {
      observations.push_back(m);
      if (!m.wants_chunk) return;
      ++requests;
      if (skip > 0 && requests % skip == 0) return;
      transport.Publish("SGAD_ACT_" + m.client_id,
                        ChunkFor(m, {m.obs[18] + 1.0 * m.step, m.obs[19]}, seq++));
    });
    transport.Subscribe<episode_event_t>("SGAD_EPISODE", [this](const episode_event_t& e, const MessageInfo&) {
      events.push_back(e);
    });
  }
  Transport& transport;
  int skip;
  int requests = 0;
  int64_t seq = 0;
  std::vector<observation_t> observations;
  std::vector<episode_event_t> events;
};

/// Answers every observation that wants a chunk with a stay-put chunk changed by `edit`,
/// and counts the requests.
void AnswerEdited(Transport& transport, int* requests, std::function<void(action_chunk_t&)> edit) {
  transport.Subscribe<observation_t>("SGAD_OBS_sim0", [&transport, requests, edit](const observation_t& m,
                                                                                   const MessageInfo&) {
    if (!m.wants_chunk) return;
    ++*requests;
    action_chunk_t c = ChunkFor(m, {m.obs[18], m.obs[19]}, *requests);
    edit(c);
    transport.Publish("SGAD_ACT_sim0", c);
  });
}

SimNodeConfig Config(int horizon) {
  SimNodeConfig c;
  c.lcm.url = "memq://";
  c.task = "push_t";
  c.task_config.horizon = horizon;
  c.action_horizon = 4;
  c.chunk_timeout_s = 0.05;
  c.seed = 7;
  c.episodes = 2;
  return c;
}

}  // namespace

TEST_CASE("lockstep episodes execute h actions of each answered chunk", "[sim_node]") {
  const SimNodeConfig config = Config(12);
  Transport transport(config.lcm);
  Responder responder(transport);
  SimNode node(config, transport, "yaml\n");
  const std::vector<EpisodeOutcome> out = node.Run();
  REQUIRE(out.size() == 2);
  CHECK(out[0].seed == 7);
  CHECK(out[1].seed == 8);
  CHECK(out[0].episode_id == 0);
  CHECK(out[1].episode_id == 1);
  CHECK(out[0].held_steps == 0);
  CHECK(out[0].chunks_refused == 0);
  // One request per h = 4 steps: steps 0, 4, 8.
  CHECK(responder.requests == 6);
  // Each episode: 13 observations (steps 0..12), the last one done.
  transport.Handle(std::chrono::milliseconds(10));
  int episode0 = 0;
  for (const observation_t& o : responder.observations) {
    if (o.episode_id != 0) continue;
    CHECK(o.step == episode0);
    CHECK(o.wants_chunk == (o.step % 4 == 0 && o.step < 12));
    CHECK(o.state_dim > 0);
    if (o.step > 0) {
      REQUIRE(o.action_dim == 2);
      // The action executed at step s-1 came from the chunk answering step 4*floor((s-1)/4).
      const int answered = 4 * ((o.step - 1) / 4);
      CHECK(o.action[1] == Approx(responder.observations[static_cast<size_t>(answered)].obs[19]));
      CHECK_FALSE(o.held);
    }
    ++episode0;
  }
  CHECK(episode0 == 13);
  CHECK(responder.observations[12].done);
  // Lifecycle: RESET, START, END per episode, with the seed and score.
  REQUIRE(responder.events.size() == 6);
  CHECK(responder.events[0].event == episode_event_t::RESET);
  CHECK(responder.events[1].event == episode_event_t::START);
  CHECK(responder.events[2].event == episode_event_t::END);
  CHECK(responder.events[2].num_steps == 12);
  CHECK(responder.events[2].seed == 7);
}

TEST_CASE("a missing chunk holds the safe action and the episode goes on", "[sim_node]") {
  SimNodeConfig config = Config(12);
  config.episodes = 1;
  Transport transport(config.lcm);
  Responder responder(transport, 2);  // every second request goes unanswered
  SimNode node(config, transport, "yaml\n");
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(o.steps == 12);
  CHECK(o.held_steps > 0);
  // Lockstep: each unanswered wait ran out the chunk timeout, which makes the episode late.
  CHECK(o.late_chunks == o.held_steps);
  transport.Handle(std::chrono::milliseconds(10));
  bool saw_held = false;
  for (const observation_t& m : responder.observations) saw_held = saw_held || m.held;
  CHECK(saw_held);
}

TEST_CASE("the same seed gives the same lockstep episode", "[sim_node]") {
  auto run = [] {
    SimNodeConfig config = Config(10);
    config.episodes = 1;
    Transport transport(config.lcm);
    Responder responder(transport);
    SimNode node(config, transport, "yaml\n");
    node.Run();
    transport.Handle(std::chrono::milliseconds(10));
    std::vector<std::vector<double>> obs;
    for (const observation_t& m : responder.observations) obs.push_back(m.obs);
    return obs;
  };
  CHECK(run() == run());
}

TEST_CASE("commands reset with a seed and overrides, and shut down", "[sim_node]") {
  SimNodeConfig config = Config(6);
  config.episodes = 0;
  Transport transport(config.lcm);
  Responder responder(transport);
  int64_t seq = 0;
  auto command = [&](int8_t what, int64_t seed, std::vector<std::string> overrides) {
    sim_command_t c;
    c.utime = NowUtime();
    c.seq = seq++;
    c.client_id = "*";
    c.command = what;
    c.seed = seed;
    c.num_overrides = static_cast<int32_t>(overrides.size());
    c.overrides = std::move(overrides);
    transport.Publish("SGAD_SIM_CMD", c);
  };
  // A scripted runner: the next command goes out when an episode ends.
  transport.Subscribe<episode_event_t>("SGAD_EPISODE", [&](const episode_event_t& e, const MessageInfo&) {
    if (e.event != episode_event_t::END) return;
    if (e.seed == 99) {
      command(sim_command_t::RESET, 5, {"task_config.bogus=1"});  // refused, logged
      command(sim_command_t::RESET, 6, {});
    } else {
      command(sim_command_t::SHUTDOWN, 0, {});
    }
  });
  SimNode node(config, transport, "yaml\n");
  command(sim_command_t::RESET, 99, {"task_config.horizon=4"});
  const std::vector<EpisodeOutcome> out = node.Run();
  REQUIRE(out.size() == 2);
  CHECK(out[0].seed == 99);
  CHECK(out[0].steps == 4);
  CHECK(out[1].seed == 6);
  CHECK(out[1].steps == 4);  // the override stays in effect
}

TEST_CASE("the published config is the effective one: a default horizon and control are resolved",
          "[sim_node]") {
  std::vector<std::string> published;
  SimNodeConfig config = Config(0);  // 0: the task's default
  config.episodes = 1;
  config.task_config.drift.target = "block";
  config.task_config.drift.velocity_x = 1.0;
  Transport transport(config.lcm);
  transport.Subscribe<process_config_t>("SGAD_CONFIG", [&](const process_config_t& m, const MessageInfo&) {
    published.push_back(m.yaml);
  });
  SimNode node(config, transport, ConfigToYaml(config));
  transport.Handle(std::chrono::milliseconds(10));
  REQUIRE(published.size() == 1);
  const SimNodeConfig effective = ParseConfig<SimNodeConfig>(published[0]);
  CHECK(effective.task_config.horizon == 400);  // PushT under drift
  CHECK(effective.task_config.control == "position");  // PushT's only control
  CHECK(effective.task_config.drift.target == "block");
  CHECK(effective.action_horizon == config.action_horizon);
  // A given horizon is published as it is, and a text that is not a config passes.
  SimNodeConfig fixed = Config(6);
  fixed.client_id = "sim1";
  SimNode other(fixed, transport, ConfigToYaml(fixed));
  SimNode opaque(fixed, transport, "not: [a config\n");
  transport.Handle(std::chrono::milliseconds(10));
  transport.Handle(std::chrono::milliseconds(10));
  REQUIRE(published.size() == 3);
  CHECK(ParseConfig<SimNodeConfig>(published[1]).task_config.horizon == 6);
  CHECK(published[2] == "not: [a config\n");
}

TEST_CASE("a re-sent command is taken once", "[sim_node]") {
  SimNodeConfig config = Config(5);
  config.episodes = 0;
  Transport transport(config.lcm);
  Responder responder(transport);
  sim_command_t reset{};
  reset.utime = NowUtime();
  reset.seq = 7;
  reset.client_id = "sim0";
  reset.command = sim_command_t::RESET;
  reset.seed = 42;
  sim_command_t shutdown = reset;
  shutdown.seq = 8;
  shutdown.command = sim_command_t::SHUTDOWN;
  int ends = 0;
  transport.Subscribe<episode_event_t>("SGAD_EPISODE", [&](const episode_event_t& e, const MessageInfo&) {
    if (e.event != episode_event_t::END) return;
    // A runner that saw no answer re-sends its last command unchanged, twice; then the
    // same seed again as a new command (new seq), which is a new episode.
    if (++ends == 1) {
      transport.Publish("SGAD_SIM_CMD", reset);
      transport.Publish("SGAD_SIM_CMD", reset);
      sim_command_t again = reset;
      again.seq = 9;
      transport.Publish("SGAD_SIM_CMD", again);
    } else {
      transport.Publish("SGAD_SIM_CMD", shutdown);
    }
  });
  SimNode node(config, transport, "yaml\n");
  transport.Publish("SGAD_SIM_CMD", reset);
  transport.Publish("SGAD_SIM_CMD", reset);  // a repeat while the first is pending
  const std::vector<EpisodeOutcome> out = node.Run();
  REQUIRE(out.size() == 2);
  CHECK(out[0].seed == 42);
  CHECK(out[1].seed == 42);
  CHECK(out[1].episode_id == out[0].episode_id + 1);
}

TEST_CASE("chunks for other clients, old episodes or wrong shapes are refused", "[sim_node]") {
  SimNodeConfig config = Config(8);
  config.episodes = 1;
  Transport transport(config.lcm);
  // A responder that answers with a wrong action size.
  int requests = 0;
  transport.Subscribe<observation_t>("SGAD_OBS_sim0", [&](const observation_t& m, const MessageInfo&) {
    if (!m.wants_chunk) return;
    ++requests;
    transport.Publish("SGAD_ACT_sim0", ChunkFor(m, {1.0, 2.0, 3.0}, 0));
  });
  config.chunk_timeout_s = 30.0;  // a refused answer must not wait for this
  SimNode node(config, transport, "yaml\n");
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  CHECK(o.held_steps == 8);
  CHECK(o.chunks_refused == requests);
  CHECK(o.late_chunks == 0);  // each step held at once (a model of another control)
}

}  // namespace sgad

namespace sgad {

TEST_CASE("lockstep refuses a chunk with fewer usable actions than h, and holds at once", "[sim_node]") {
  SimNodeConfig config = Config(6);
  config.episodes = 1;
  config.chunk_timeout_s = 30.0;  // a refused answer must not wait for this
  Transport transport(config.lcm);
  int requests = 0;
  std::vector<episode_event_t> ends;
  AnswerEdited(transport, &requests, [](action_chunk_t& c) {
    c.horizon = 4;  // start index 1: 3 usable actions, h is 4
    c.actions.resize(4);
  });
  transport.Subscribe<episode_event_t>("SGAD_EPISODE", [&](const episode_event_t& e, const MessageInfo&) {
    if (e.event == episode_event_t::END) ends.push_back(e);
  });
  SimNode node(config, transport, "yaml\n");
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  CHECK(o.steps == 6);
  CHECK(o.held_steps == 6);  // never 3 of the 4 actions: every step holds and asks again
  CHECK(requests == 6);
  CHECK(o.chunks_refused == 6);
  CHECK(o.late_chunks == 0);  // a refused answer is no wait run out
  CHECK(o.chunks_accepted == 0);
  transport.Handle(std::chrono::milliseconds(10));
  REQUIRE(ends.size() == 1);
  CHECK(ends[0].chunks_refused == 6);
  CHECK(ends[0].chunks_accepted == 0);
}

TEST_CASE("lockstep takes a chunk with exactly h usable actions", "[sim_node]") {
  SimNodeConfig config = Config(8);
  config.episodes = 1;
  Transport transport(config.lcm);
  int requests = 0;
  AnswerEdited(transport, &requests, [](action_chunk_t& c) {
    c.horizon = 5;  // start index 1: 4 usable actions = h
    c.actions.resize(5);
  });
  SimNode node(config, transport, "yaml\n");
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(o.held_steps == 0);
  CHECK(requests == 2);
  CHECK(o.chunks_accepted == 2);
  CHECK(o.chunks_refused == 0);
}

TEST_CASE("an inconsistent chunk message is refused and counted", "[sim_node]") {
  SimNodeConfig config = Config(4);
  config.episodes = 1;
  Transport transport(config.lcm);
  int requests = 0;
  AnswerEdited(transport, &requests, [](action_chunk_t& c) { c.start_index = c.horizon; });  // outside [0, H)
  SimNode node(config, transport, "yaml\n");
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(o.held_steps == 4);
  CHECK(o.chunks_refused == requests);
}

}  // namespace sgad

// ---- Loss: what a simulator does so that a lost message changes nothing ----

namespace sgad {
namespace {

/// Publishes an acknowledgement of `episode` of sim0 from `sender`.
void Ack(Transport& t, const std::string& sender, int64_t episode, std::vector<int> missing = {}) {
  EpisodeAck a;
  a.utime = NowUtime();
  a.sender = sender;
  a.client_id = "sim0";
  a.episode_id = episode;
  a.missing_steps = std::move(missing);
  PublishMessage(t, "SGAD_EPISODE_ACK", a);
}

}  // namespace

TEST_CASE("every observation carries the obs of the steps before it", "[sim_node]") {
  SimNodeConfig config = Config(9);
  config.episodes = 1;
  config.obs_history = 3;
  Transport transport(config.lcm);
  Responder responder(transport);
  SimNode node(config, transport, "yaml\n");
  node.Run();
  transport.Handle(std::chrono::milliseconds(10));  // the last observation
  const std::vector<observation_t>& seen = responder.observations;
  REQUIRE(seen.size() == 10);
  for (size_t k = 0; k < seen.size(); ++k) {
    INFO("step " << k);
    const size_t first = k >= 3 ? k - 3 : 0;
    REQUIRE(seen[k].num_history == static_cast<int>(k - first));
    for (size_t j = first; j < k; ++j) CHECK(seen[k].history[j - first] == seen[j].obs);
  }
}

TEST_CASE("END is re-sent, unchanged but for its time, until every process named acknowledges it",
          "[sim_node]") {
  SimNodeConfig config = Config(5);
  config.episodes = 1;
  config.end_ack_from = {"rollout", "logger"};
  config.end_resend_s = 0.01;
  Transport transport(config.lcm);
  Responder responder(transport);
  std::vector<EpisodeEvent> ends;
  SubscribeMessages<EpisodeEvent>(transport, "SGAD_EPISODE", [&](const EpisodeEvent& e, const MessageInfo&) {
    if (e.kind != EpisodeEventKind::kEnd) return;
    ends.push_back(e);
    if (ends.size() == 2) Ack(transport, "rollout", e.outcome.episode_id);
    if (ends.size() == 2) Ack(transport, "stranger", e.outcome.episode_id);  // not waited for
    if (ends.size() == 4) Ack(transport, "logger", e.outcome.episode_id + 1);  // another episode
    if (ends.size() == 5) Ack(transport, "logger", e.outcome.episode_id);
  });
  SimNode node(config, transport, "yaml\n");
  const std::vector<EpisodeOutcome> out = node.Run();
  REQUIRE(out.size() == 1);
  REQUIRE(ends.size() >= 5);
  for (const EpisodeEvent& e : ends) {
    CHECK(e.seq == ends[0].seq);  // receivers take it once by client, episode and seq
    CHECK(e.outcome.steps == 5);
  }
  CHECK(node.unacknowledged_ends() == 0);
}

TEST_CASE("an END nobody acknowledges is given up after end_ack_timeout_s, counted", "[sim_node]") {
  SimNodeConfig config = Config(4);
  config.episodes = 2;
  config.end_ack_from = {"rollout"};
  config.end_resend_s = 0.02;
  config.end_ack_timeout_s = 0.1;
  Transport transport(config.lcm);
  Responder responder(transport);
  SimNode node(config, transport, "yaml\n");
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(node.Run().size() == 2);
  CHECK(std::chrono::steady_clock::now() - t0 >= std::chrono::milliseconds(200));
  CHECK(node.unacknowledged_ends() == 2);
}

TEST_CASE("observations a logger asks for are re-published on the fill channel", "[sim_node]") {
  SimNodeConfig config = Config(6);
  config.episodes = 1;
  config.end_ack_from = {"logger"};
  config.end_resend_s = 0.01;
  Transport transport(config.lcm);
  Responder responder(transport);
  std::vector<Observation> fills;
  int64_t episode = -1;
  SubscribeMessages<EpisodeEvent>(transport, "SGAD_EPISODE", [&](const EpisodeEvent& e, const MessageInfo&) {
    if (e.kind != EpisodeEventKind::kEnd || episode >= 0) return;
    episode = e.outcome.episode_id;
    Ack(transport, "logger", episode, {1, 4, 99});  // 99: no such step, ignored
  });
  SubscribeMessages<Observation>(transport, "SGAD_FILL", [&](const Observation& o, const MessageInfo&) {
    fills.push_back(o);
    if (fills.size() == 2) Ack(transport, "logger", episode);
  });
  SimNode node(config, transport, "yaml\n");
  node.Run();
  REQUIRE(fills.size() == 2);
  CHECK(node.filled_observations() == 2);
  CHECK(node.unacknowledged_ends() == 0);
  const std::vector<observation_t>& seen = responder.observations;
  for (const Observation& f : fills) {
    REQUIRE((f.step == 1 || f.step == 4));
    const observation_t& original = seen.at(static_cast<size_t>(f.step));
    CHECK(f.seq == original.seq);
    CHECK(f.obs == original.obs);
    CHECK(f.state == original.state);
    CHECK(f.action == original.action);
    CHECK(static_cast<int>(f.history.size()) == original.num_history);
  }
}

TEST_CASE("a repeated RESET of the running episode gets its START again", "[sim_node]") {
  SimNodeConfig config = Config(12);
  config.episodes = 0;
  Transport transport(config.lcm);
  Responder responder(transport);
  SimCommand reset;
  reset.utime = NowUtime();
  reset.seq = 3;
  reset.client_id = "sim0";
  reset.seed = 11;
  std::vector<EpisodeEvent> starts;
  SubscribeMessages<EpisodeEvent>(transport, "SGAD_EPISODE", [&](const EpisodeEvent& e, const MessageInfo&) {
    if (e.kind == EpisodeEventKind::kStart) {
      starts.push_back(e);
      if (starts.size() == 1) PublishMessage(transport, "SGAD_SIM_CMD", reset);  // START "lost"
    }
    if (e.kind == EpisodeEventKind::kEnd) {
      PublishMessage(transport, "SGAD_SIM_CMD", reset);  // after the episode: nothing again
      SimCommand shutdown = reset;
      shutdown.seq = 4;
      shutdown.kind = SimCommandKind::kShutdown;
      PublishMessage(transport, "SGAD_SIM_CMD", shutdown);
    }
  });
  SimNode node(config, transport, "yaml\n");
  PublishMessage(transport, "SGAD_SIM_CMD", reset);
  REQUIRE(node.Run().size() == 1);
  REQUIRE(starts.size() == 2);
  CHECK(starts[1].seq == starts[0].seq);
  CHECK(starts[1].outcome.seed == 11);
}

TEST_CASE("lockstep refuses a chunk with non-finite actions and holds at once", "[sim_node]") {
  SimNodeConfig config = Config(6);
  config.episodes = 1;
  config.chunk_timeout_s = 30.0;  // a refused answer must not wait for this
  Transport transport(config.lcm);
  int requests = 0;
  AnswerEdited(transport, &requests, [](action_chunk_t& c) {
    c.actions.back().back() = std::numeric_limits<double>::quiet_NaN();
  });
  SimNode node(config, transport, "yaml\n");
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  CHECK(o.steps == 6);
  CHECK(o.held_steps == 6);
  CHECK(requests == 6);
  CHECK(o.chunks_refused == 6);
  CHECK(o.chunks_accepted == 0);
}

TEST_CASE("an emulated delay d runs each chunk from d steps after its observation, at its index for the step",
          "[sim_node]") {
  for (const auto& [h, d] : std::vector<std::pair<int, int>>{{4, 2}, {1, 2}, {4, 4}, {2, 1}}) {
    CAPTURE(h, d);
    SimNodeConfig config = Config(12);
    config.episodes = 1;
    config.action_horizon = h;
    config.lockstep_delay_steps = d;
    Transport transport(config.lcm);
    int requests = 0;
    // Action k of the chunk answering step r is (100 + r + k/100, 100): the executed
    // action names the chunk and the index it came from.
    AnswerEdited(transport, &requests, [](action_chunk_t& c) {
      for (int k = 0; k < c.horizon; ++k) c.actions[k] = {100.0 + c.obs_step + k / 100.0, 100.0};
    });
    std::vector<observation_t> seen;
    transport.Subscribe<observation_t>("SGAD_OBS_sim0", [&](const observation_t& m, const MessageInfo&) {
      seen.push_back(m);
    });
    SimNode node(config, transport, "yaml\n");
    const EpisodeOutcome o = node.Run().at(0);
    transport.Handle(std::chrono::milliseconds(10));
    CHECK(o.steps == 12);
    CHECK(o.held_steps == d);  // nothing to run before the first answer takes effect
    CHECK(o.delay_steps_max == d);
    CHECK(o.delay_steps_mean == d);
    CHECK(requests == 12 / h);
    CHECK(o.chunks_refused == 0);
    REQUIRE(seen.size() == 13);
    for (const observation_t& m : seen) {
      CHECK(m.wants_chunk == (m.step % h == 0 && m.step < 12));
      if (m.step == 0) continue;
      const int s = m.step - 1;  // the step whose action this observation reports
      if (s < d) {
        CHECK(m.held);
        continue;
      }
      REQUIRE_FALSE(m.held);
      const int answered = h * ((s - d) / h);  // the newest request r with r + d <= s
      CHECK(m.action[0] == Approx(100.0 + answered + (1 + s - answered) / 100.0));
      // The delay reported is d once a chunk has been taken into execution.
      CHECK(m.delay_steps == (m.step > d ? d : 0));
    }
  }
}

TEST_CASE("an emulated delay d needs h + d usable actions, and the lockstep clock", "[sim_node]") {
  SimNodeConfig config = Config(6);
  config.episodes = 1;
  config.lockstep_delay_steps = 2;
  Transport transport(config.lcm);
  int requests = 0;
  AnswerEdited(transport, &requests, [](action_chunk_t& c) {
    c.horizon = 6;  // start index 1: 5 usable actions, h + d is 6
    c.actions.resize(6);
  });
  SimNode node(config, transport, "yaml\n");
  const EpisodeOutcome o = node.Run().at(0);
  CHECK(o.held_steps == 6);
  CHECK(o.chunks_accepted == 0);
  CHECK(o.chunks_refused == requests);

  config.clock = "realtime";
  Transport other(config.lcm);
  CHECK_THROWS_WITH(SimNode(config, other, "yaml\n"),
                    Catch::Contains("lockstep_delay_steps 2 needs clock lockstep"));
}

}  // namespace sgad
