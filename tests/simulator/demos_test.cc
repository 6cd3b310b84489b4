#include "simulator/demos.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"
#include "simulator/registry.h"
#include "simulator/tasks/block_push/block_push.h"
#include "tests/simulator/demos_test_support.h"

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
  DemosConfig config = TestDemosConfig("push_t", 6, 3);
  const std::string path = config.out;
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
  const Json line = ParseJsonLine(summary.Json(), "demos summary");
  CHECK(line.at("task") == "push_t");
  CHECK(line.at("attempted") == 6);
  CHECK(line.at("succeeded") == summary.succeeded);
  CHECK(line.at("mean_score").get<double>() == summary.mean_score);

  RobomimicReader reader(path);
  const Json env_args = ParseJsonLine(reader.EnvArgs(), "env_args");
  CHECK(env_args.at("env_name") == "push_t");
  CHECK(env_args.at("env_kwargs").at("horizon") == 300);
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
    ++modes[std::get<std::string>(e.attributes.at("mode"))];
    CHECK(std::holds_alternative<uint64_t>(e.attributes.at("seed")));  // the task seed, typed
  }
  // PushT's expert has no variance knob, so the file does not claim a level.
  const std::vector<std::string> data_attrs = reader.DataAttributeNames();
  CHECK(std::count(data_attrs.begin(), data_attrs.end(), "expert_variance") == 0);
  CHECK(reader.DataAttribute("generator") == "sgad-demos");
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

TEST_CASE("Demos of an expert with a variance knob record its level", "[demos][robomimic]") {
  DemosConfig config = TestDemosConfig("lift", 1, 2);
  const std::string path = config.out;
  config.expert.variance = "medium";
  GenerateDemos(config);
  const RobomimicReader reader(path);
  CHECK(reader.DataAttribute("expert_variance") == "medium");
  std::remove(path.c_str());
}

TEST_CASE("Demos under position control record 10-D goals and the control", "[demos][robomimic]") {
  DemosConfig config = TestDemosConfig("lift", 2, 3);
  config.out = std::string(SGAD_BINARY_DIR) + "/demos_test_lift_position.h5";
  config.task_config.control = "position";
  const DemosSummary summary = GenerateDemos(config);
  REQUIRE(summary.succeeded == 2);
  RobomimicReader reader(config.out);
  CHECK(ParseJsonLine(reader.EnvArgs(), "env_args").at("env_kwargs").at("control") == "position");
  for (const std::string& name : reader.DemoNames()) {
    const RobomimicEpisode e = reader.ReadEpisode(name);
    REQUIRE(e.actions.cols() == 10);
    // Each recorded goal is the grip point the next observation shows.
    const RowMatrix& next = e.next_obs.at("robot0_eef_pos");
    CHECK((next - e.actions.leftCols(3)).cwiseAbs().maxCoeff() < 1e-9);
  }
  config.task_config.control = "velocity";
  CHECK_THROWS_WITH(GenerateDemos(config), Catch::Contains("valid controls: delta, position"));
}

TEST_CASE("Action noise perturbs what runs, not what is recorded", "[demos][robomimic]") {
  // BlockPush's action is the effector target's position, and the expert never asks for
  // more than one step's move, so the executed action is next_obs's
  // effector_target_translation.
  auto executed_minus_recorded = [](const RobomimicEpisode& e) {
    const RowMatrix& next = e.next_obs.at("effector_target_translation");
    return (next - e.actions).cwiseAbs().maxCoeff();
  };
  auto read_all = [](const std::string& path) {
    RobomimicReader reader(path);
    std::vector<RobomimicEpisode> episodes;
    for (const std::string& name : reader.DemoNames()) episodes.push_back(reader.ReadEpisode(name));
    return episodes;
  };
  DemosConfig config = TestDemosConfig("block_push", 4, 5);
  const std::string path = config.out;
  GenerateDemos(config);
  const std::vector<RobomimicEpisode> clean = read_all(path);
  {
    const RobomimicReader reader(path);
    const std::vector<std::string> attrs = reader.DataAttributeNames();
    CHECK(std::count(attrs.begin(), attrs.end(), "action_noise") == 0);
    CHECK(std::count(attrs.begin(), attrs.end(), "action_noise_sigma") == 0);
  }
  REQUIRE(!clean.empty());
  for (const RobomimicEpisode& e : clean) CHECK(executed_minus_recorded(e) < 1e-12);

  config.action_noise.type = "gaussian";
  config.action_noise.sigma = 0.03;
  const DemosSummary summary = GenerateDemos(config);
  REQUIRE(summary.succeeded >= 1);
  const std::vector<RobomimicEpisode> noisy = read_all(path);
  {
    const RobomimicReader reader(path);
    CHECK(reader.DataAttribute("action_noise") == "gaussian");
    CHECK(reader.TypedDataAttribute("action_noise_sigma") == AttributeValue(0.03));
  }
  for (const RobomimicEpisode& e : noisy) {
    CHECK(executed_minus_recorded(e) > 1e-3);  // 0.03 half-ranges is 9 mm of noise a step
    for (Eigen::Index t = 0; t < e.actions.rows(); ++t) {  // the expert's own points
      CHECK((e.actions.row(t) - e.obs.at("effector_target_translation").row(t)).cwiseAbs().maxCoeff() <=
            kBlockPushMaxStep + 1e-12);
    }
  }
  CHECK(noisy.front().obs.at("block_translation") != clean.front().obs.at("block_translation"));
  // Seeded: the same config gives the same file contents.
  GenerateDemos(config);
  const std::vector<RobomimicEpisode> again = read_all(path);
  REQUIRE(again.size() == noisy.size());
  for (size_t i = 0; i < again.size(); ++i) {
    CHECK(again[i].actions == noisy[i].actions);
    CHECK(again[i].obs.at("block_translation") == noisy[i].obs.at("block_translation"));
  }
  // Correlated noise records its correlation too, and runs other states than i.i.d. noise.
  config.action_noise.type = "correlated";
  config.action_noise.correlation = 0.8;
  GenerateDemos(config);
  {
    const RobomimicReader reader(path);
    CHECK(reader.DataAttribute("action_noise") == "correlated");
    CHECK(reader.TypedDataAttribute("action_noise_correlation") == AttributeValue(0.8));
  }
  const std::vector<RobomimicEpisode> correlated = read_all(path);
  REQUIRE(!correlated.empty());
  CHECK(correlated.front().obs.at("block_translation") != noisy.front().obs.at("block_translation"));
  std::remove(path.c_str());
}

TEST_CASE("Demo generation rejects bad configs", "[demos]") {
  DemosConfig config;
  config.task = "nope";
  CHECK_THROWS_WITH(GenerateDemos(config), Catch::Contains("valid tasks"));
  config.task = "push_t";
  config.episodes = 0;
  CHECK_THROWS_AS(GenerateDemos(config), ConfigError);
  config.episodes = 1;
  config.action_noise.type = "gaussian";
  config.action_noise.sigma = -0.1;
  CHECK_THROWS_WITH(GenerateDemos(config), Catch::Contains("sigma"));
}

}  // namespace
}  // namespace sgad
