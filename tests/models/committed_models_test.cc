// Every trained model committed in models/ loads with the config that trained it and fits
// its task: observation keys and sizes as the simulator publishes them, the action size,
// inference-only files, and one sampled chunk of the right shape inside the action
// bounds. A retrain that breaks a model, or a task whose observation changes under a
// model, fails here.

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include "common/config/config.h"
#include "model/checkpoint.h"
#include "model/policy.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

std::filesystem::path SourcePath(const std::string& relative) {
  return std::filesystem::path(SGAD_SOURCE_DIR) / relative;
}

/// A committed model: the pair models/<name>_{strong,weak}.h5 trained by
/// configs/policy/<name>_ddpm.yaml, or a flow-matching head models/<name>.h5 (<name> =
/// <base>_flow, one file, no weak model) trained by configs/policy/<name>.yaml; either is
/// measured on `task` by configs/rollout/<base>_static.yaml (<base> = <name> for a pair),
/// under the control its sim_overrides name (task_config.control=...; none: the default).
struct CommittedModel {
  std::string name;
  std::string task;
  std::string control;                ///< TaskConfig::control the rollout config sets
  std::string config;                 ///< the training config, relative to the source tree
  std::vector<std::string> variants;  ///< file suffixes: "_strong", "_weak", or "" (flow head)
};

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Every model in models/, found by its file names; the task is the one its rollout
/// config names.
std::vector<CommittedModel> CommittedModels() {
  std::set<std::string> pairs, flows;
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath("models"))) {
    const std::string file = entry.path().filename().string();
    for (const std::string suffix : {"_strong.h5", "_weak.h5"}) {
      if (EndsWith(file, suffix)) pairs.insert(file.substr(0, file.size() - suffix.size()));
    }
    if (EndsWith(file, "_flow.h5")) flows.insert(file.substr(0, file.size() - 3));
  }
  std::vector<CommittedModel> models;
  const auto add = [&](const std::string& name, const std::string& base, const std::string& config,
                       std::vector<std::string> variants) {
    const std::filesystem::path rollout = SourcePath("configs/rollout/" + base + "_static.yaml");
    INFO(rollout.string());
    REQUIRE(std::filesystem::exists(rollout));
    const YAML::Node yaml = YAML::LoadFile(rollout.string());
    std::string control;
    const std::string key = "task_config.control=";
    if (yaml["sim_overrides"]) {
      for (const YAML::Node& o : yaml["sim_overrides"]) {
        const std::string text = o.as<std::string>();
        if (text.rfind(key, 0) == 0) control = text.substr(key.size());
      }
    }
    models.push_back({name, yaml["task"].as<std::string>(), control, config, std::move(variants)});
  };
  for (const std::string& name : pairs) {
    add(name, name, "configs/policy/" + name + "_ddpm.yaml", {"_strong", "_weak"});
  }
  for (const std::string& name : flows) {
    add(name, name.substr(0, name.size() - 5), "configs/policy/" + name + ".yaml", {""});
  }
  return models;
}

/// The (O x To) history of `task`'s current observation repeated To times, with the
/// keys `keys` taken out by name, as the policy service does.
Eigen::MatrixXd ObservationHistory(const Task& task, const std::vector<std::string>& keys, int obs_dim,
                                   int obs_horizon) {
  const std::map<std::string, Eigen::VectorXd> by_key = task.ObservationByKey();
  Eigen::VectorXd obs(obs_dim);
  int offset = 0;
  for (const std::string& key : keys) {
    const Eigen::VectorXd& part = by_key.at(key);
    REQUIRE(offset + part.size() <= obs_dim);
    obs.segment(offset, part.size()) = part;
    offset += static_cast<int>(part.size());
  }
  REQUIRE(offset == obs_dim);
  return obs.replicate(1, obs_horizon);
}

TEST_CASE("models/ holds strong and weak pairs and flow heads, PushT and Lift among them", "[models]") {
  std::set<std::string> found, expected;
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath("models"))) {
    if (entry.path().extension() == ".h5") found.insert(entry.path().filename().string());
  }
  std::set<std::string> names;
  for (const CommittedModel& m : CommittedModels()) {
    names.insert(m.name);
    for (const std::string& variant : m.variants) expected.insert(m.name + variant + ".h5");
  }
  CHECK(found == expected);  // every file is a complete pair or a flow head
  CHECK(names.count("pusht") == 1);
  CHECK(names.count("lift") == 1);
  CHECK(names.count("pusht_flow") == 1);
  CHECK(names.count("lift_flow") == 1);
}

TEST_CASE("Committed models fit their task's observation and action", "[models]") {
  for (const CommittedModel& m : CommittedModels()) {
    INFO(m.config);
    const TrainingRunConfig trained = LoadConfig<TrainingRunConfig>(SourcePath(m.config).string());
    TaskConfig task_config;
    task_config.control = m.control;
    std::unique_ptr<Task> task = MakeTask(m.task, task_config);
    std::map<std::string, int> task_keys;
    for (const ObsKey& key : task->ObservationKeys()) task_keys[key.name] = key.size;

    for (const std::string& variant : m.variants) {
      const std::string path = SourcePath("models/" + m.name + variant + ".h5").string();
      INFO(path);
      const Checkpoint ckpt = LoadCheckpoint(path);
      CHECK_FALSE(ckpt.train_state.has_value());  // inference-only

      // The checkpoint's policy is the config's, with the dims resolved from the data.
      PolicyConfig expected = trained.policy;
      expected.obs_dim = ckpt.config.policy.obs_dim;
      expected.action_dim = ckpt.config.policy.action_dim;
      expected.action_reference_row = ckpt.config.policy.action_reference_row;
      expected.action_reference_dim = ckpt.config.policy.action_reference_dim;
      CHECK(ConfigToYaml(ckpt.config.policy) == ConfigToYaml(expected));

      // Observation: every key is one the task publishes, and the sizes add up.
      int obs_dim = 0;
      for (const std::string& key : expected.obs_keys) {
        INFO("observation key " << key);
        REQUIRE(task_keys.count(key) == 1);
        obs_dim += task_keys.at(key);
      }
      CHECK(expected.obs_dim == obs_dim);
      CHECK(ckpt.obs_normalizer.dim() == obs_dim);
      CHECK(expected.action_dim == task->ActionSize());
      CHECK(ckpt.action_normalizer.dim() == task->ActionSize());

      // One chunk from the task's first observation: (A x H), finite, inside the bounds.
      const Policy policy = Policy::Load(path);
      task->Reset(7);
      const std::vector<Eigen::MatrixXd> chunks = policy.Sample(
          {ObservationHistory(*task, expected.obs_keys, obs_dim, expected.obs_horizon)}, {11});
      REQUIRE(chunks.size() == 1);
      const Eigen::MatrixXd& chunk = chunks[0];
      REQUIRE(chunk.rows() == task->ActionSize());
      REQUIRE(chunk.cols() == expected.horizon);
      CHECK(chunk.allFinite());
      const Eigen::VectorXd low = task->ActionLow(), high = task->ActionHigh();
      for (int a = 0; a < chunk.rows(); ++a) {
        INFO("action dim " << a);
        // DDPM clips its estimate to the demonstrations' range, which lies inside the
        // bounds: allow float rounding of the [-1, 1] round trip. A flow head has no clip
        // (the task clamps each executed action to its bounds): allow 10% of the range,
        // which a diverging head exceeds.
        // Relative actions are clipped to their offsets' range instead, so the chunk may
        // leave the bounds by what that clip allows: 10% of the range, as a flow head.
        const bool flow_head = m.variants.front().empty();
        const bool unclipped = flow_head || expected.relative_actions();
        const double slack = unclipped ? 0.1 * (high(a) - low(a)) : 1e-5 * (1.0 + high(a) - low(a));
        CHECK(chunk.row(a).minCoeff() >= low(a) - slack);
        CHECK(chunk.row(a).maxCoeff() <= high(a) + slack);
      }
    }
  }
}

}  // namespace
}  // namespace sgad
