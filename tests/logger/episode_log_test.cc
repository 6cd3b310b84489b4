#include "logger/episode_log.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

Observation Obs(int step, bool done = false) {
  Observation o;
  o.step = step;
  o.seq = 100 + step;
  o.obs = {1.0 * step, 10.0 * step, -1.0 * step};
  if (step > 0) o.action = {0.5 * step, 0.25 * step};
  o.reward = 0.1 * step;
  o.done = done;
  o.state = {static_cast<double>(step)};
  return o;
}

}  // namespace

TEST_CASE("observations pair up into robomimic samples", "[logger]") {
  EpisodeLog log("sim0", 2, "push_t");
  for (int s = 0; s <= 3; ++s) log.AddObservation(Obs(s, s == 3));
  Observation resent = Obs(1);
  resent.obs = {99, 99, 99};
  log.AddObservation(resent);  // a retransmission: the first copy stays
  EpisodeOutcome outcome;
  outcome.seed = 7;
  outcome.steps = 3;
  outcome.score = 0.5;
  log.SetOutcome(outcome);
  CHECK(log.has_final_observation());

  const RobomimicEpisode e = log.ToRobomimic({{"a", 1}, {"b", 2}});
  REQUIRE(e.NumSamples() == 3);
  CHECK(e.obs.at("a")(1, 0) == 1.0);            // obs of step 1, not the re-sent copy
  CHECK(e.obs.at("b")(2, 0) == 20.0);
  CHECK(e.next_obs.at("a")(2, 0) == 3.0);       // next_obs[t] = obs of step t+1
  CHECK(e.actions(0, 0) == 0.5);                // actions[t] led from step t to t+1
  CHECK(e.rewards[2] == Approx(0.3));
  CHECK(e.dones == std::vector<int64_t>{0, 0, 1});
  CHECK(e.states(1, 0) == 1.0);
  CHECK(e.attributes.at("seed") == AttributeValue(int64_t{7}));
  CHECK(e.attributes.at("missing_observations") == AttributeValue(int64_t{0}));
  CHECK(e.attributes.at("score") == AttributeValue(0.5));
  CHECK(e.attributes.at("success") == AttributeValue(false));
  CHECK(e.extras.at("sim").at("step")(2, 0) == 2.0);
  CHECK_NOTHROW(e.Validate());
}

TEST_CASE("keys that do not add up fall back to one obs key", "[logger]") {
  EpisodeLog log("sim0", 0, "unknown");
  log.AddObservation(Obs(0));
  log.AddObservation(Obs(1));
  const RobomimicEpisode e = log.ToRobomimic({{"a", 5}});
  REQUIRE(e.obs.count("obs") == 1);
  CHECK(e.obs.at("obs").cols() == 3);
}

TEST_CASE("chunks are recorded once each, beside the samples", "[logger]") {
  EpisodeLog log("sim0", 0, "push_t");
  log.AddObservation(Obs(0));
  log.AddObservation(Obs(1));
  ActionChunk c;
  c.obs_seq = 100;
  c.horizon = 2;
  c.action_dim = 2;
  c.actions = {1, 2, 3, 4};
  c.latency_us = 1500;
  c.sampler.name = "selfgad";
  c.sampler.beta = 30;
  c.sampler.action_horizon = 1;
  log.AddChunk(c);
  log.AddChunk(c);  // re-sent answer
  const RobomimicEpisode e = log.ToRobomimic({});
  REQUIRE(e.extras.at("chunks").at("actions").rows() == 1);
  CHECK(e.extras.at("chunks").at("actions")(0, 3) == 4.0);
  CHECK(e.extras.at("chunks").at("latency_us")(0, 0) == 1500.0);
  CHECK(e.extras.at("chunks").at("action_horizon")(0, 0) == 1.0);
  CHECK(e.attributes.at("sampler") == AttributeValue(std::string("selfgad")));
}

TEST_CASE("the observations' own named keys split obs", "[logger]") {
  EpisodeLog log("robot7", 0, "a_real_robot");
  for (int s = 0; s <= 2; ++s) {
    Observation o = Obs(s);
    o.obs_keys = {"joint_pos", "gripper"};
    o.obs_key_sizes = {2, 1};
    log.AddObservation(o);
  }
  const RobomimicEpisode e = log.ToRobomimic();
  REQUIRE(e.obs.size() == 2);
  CHECK(e.obs.at("joint_pos").cols() == 2);
  CHECK(e.obs.at("gripper")(1, 0) == -1.0);
  CHECK(e.next_obs.at("joint_pos")(1, 1) == 20.0);
}

TEST_CASE("keys that change within an episode are refused", "[logger]") {
  EpisodeLog log("sim0", 0, "push_t");
  Observation a = Obs(0), b = Obs(1);
  a.obs_keys = {"x"};
  a.obs_key_sizes = {3};
  b.obs_keys = {"y"};
  b.obs_key_sizes = {3};
  log.AddObservation(a);
  log.AddObservation(b);
  CHECK_THROWS_WITH(log.ToRobomimic(), Catch::Contains("keys change at step 1"));
}

TEST_CASE("an episode of one observation is not a demo", "[logger]") {
  EpisodeLog log("sim0", 0, "push_t");
  log.AddObservation(Obs(0));
  CHECK_THROWS_WITH(log.ToRobomimic({}), Catch::Contains("need 2"));
}

}  // namespace sgad

namespace sgad {

TEST_CASE("an episode whose last observation has obs_dim 0 is refused, not read past", "[logger]") {
  for (bool named : {false, true}) {
    EpisodeLog log("sim0", 4, "push_t");
    for (int s = 0; s < 3; ++s) log.AddObservation(Obs(s));
    Observation last = Obs(3, true);
    last.obs.clear();  // well-formed on the wire: obs_dim 0
    log.AddObservation(last);
    INFO("named keys: " << named);
    const std::vector<std::pair<std::string, int>> keys =
        named ? std::vector<std::pair<std::string, int>>{{"a", 1}, {"b", 2}}
              : std::vector<std::pair<std::string, int>>{};
    CHECK_THROWS_WITH(log.ToRobomimic(keys),
                      Catch::Contains("observation at step 3 has 0 entries, the first has 3"));
  }
}

}  // namespace sgad
