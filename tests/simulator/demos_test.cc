#include "simulator/demos.h"

#include <cstdio>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

TEST_CASE("DeriveSeed separates episodes and streams", "[demos]") {
  std::set<uint64_t> seeds;
  for (uint64_t i = 0; i < 100; ++i) {
    seeds.insert(DeriveSeed(1, i, 0));
    seeds.insert(DeriveSeed(1, i, 1));
  }
  CHECK(seeds.size() == 200);
  CHECK(DeriveSeed(1, 5, 0) == DeriveSeed(1, 5, 0));
  CHECK(DeriveSeed(1, 5, 0) != DeriveSeed(2, 5, 0));
}

TEST_CASE("The demo file layout is robomimic's", "[demos][robomimic]") {
  const std::string path = std::string(SGAD_BINARY_DIR) + "/demos_test_push_t.h5";
  DemosConfig config;
  config.task = "push_t";
  config.episodes = 6;
  config.seed = 3;
  config.out = path;
  config.valid_fraction = 0.2;
  int calls = 0;
  const DemosSummary summary = GenerateDemos(config, [&](int done, int, int total) {
    ++calls;
    CHECK(done == calls);
    CHECK(total == 6);
  });
  CHECK(calls == 6);
  CHECK(summary.attempted == 6);
  REQUIRE(summary.succeeded >= 1);
  CHECK_THAT(summary.Json(), Catch::StartsWith("{\"task\": \"push_t\", \"attempted\": 6, \"succeeded\": "));

  RobomimicReader reader(path);
  CHECK_THAT(reader.EnvArgs(), Catch::Contains("\"env_name\": \"push_t\""));
  CHECK_THAT(reader.EnvArgs(), Catch::Contains("\"env_kwargs\""));
  const std::vector<std::string> demos = reader.DemoNames();
  REQUIRE(static_cast<int>(demos.size()) == summary.succeeded);
  int64_t total = 0;
  std::map<std::string, int> modes;
  for (const std::string& name : demos) {
    const RobomimicEpisode e = reader.ReadEpisode(name);
    const int64_t n = e.NumSamples();
    total += n;
    CHECK(reader.NumSamples(name) == n);
    CHECK(e.actions.cols() == 2);
    CHECK(e.states.rows() == n);
    CHECK(e.states.cols() == 16);
    CHECK(e.rewards.size() == n);
    REQUIRE(e.dones.size() == static_cast<size_t>(n));
    CHECK(e.dones.back() == 1);
    CHECK(e.rewards[n - 1] == 1.0);  // kept episodes end in success
    REQUIRE(e.obs.size() == 2);
    CHECK(e.obs.at("keypoint").cols() == 18);
    CHECK(e.obs.at("agent_pos").cols() == 2);
    CHECK(e.obs.at("agent_pos").rows() == n);
    // next_obs[t] is obs[t + 1].
    for (const auto& [key, m] : e.obs) {
      CHECK(e.next_obs.at(key).topRows(n - 1) == m.bottomRows(n - 1));
    }
    ++modes[e.attributes.at("mode")];
  }
  CHECK(reader.Total() == total);
  CHECK(modes == summary.modes);
  // Masks: train and valid partition the demos.
  const std::vector<std::string> train = reader.Mask("train"), valid = reader.Mask("valid");
  CHECK(train.size() + valid.size() == demos.size());
  std::set<std::string> all(train.begin(), train.end());
  all.insert(valid.begin(), valid.end());
  CHECK(all == std::set<std::string>(demos.begin(), demos.end()));
  if (demos.size() >= 2) CHECK(valid.size() >= 1);
  std::remove(path.c_str());
}

TEST_CASE("Demo generation rejects bad configs", "[demos]") {
  DemosConfig config;
  config.task = "nope";
  CHECK_THROWS_WITH(GenerateDemos(config), Catch::Contains("valid tasks"));
  config.task = "push_t";
  config.episodes = 0;
  CHECK_THROWS_AS(GenerateDemos(config), ConfigError);
}

}  // namespace
}  // namespace sgad
