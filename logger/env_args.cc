#include "logger/env_args.h"

#include <yaml-cpp/yaml.h>

#include "common/check/check.h"
#include "common/json/json.h"

namespace sgad {
namespace {

// robomimic EnvType 2 (GYM_TYPE): the environment is not a robosuite one.
constexpr int kEnvType = 2;

/// `node[key]` converted to T; throws naming `path` if it does not convert.
template <typename T>
T Scalar(const YAML::Node& node, const std::string& path) {
  SGAD_THROW_UNLESS(node.IsScalar(), "simulator config: '" + path + "' is not a scalar");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    SGAD_THROW("simulator config: '" + path + "' has the wrong type: " +
                                 node.as<std::string>());
  }
  return T();
}

}  // namespace

std::string EnvArgsFromSimConfig(const std::string& task, const std::string& sim_yaml) {
  YAML::Node root;
  try {
    root = YAML::Load(sim_yaml);
  } catch (const YAML::Exception& e) {
    SGAD_THROW(std::string("simulator config is not YAML: ") + e.what());
  }
  SGAD_THROW_UNLESS(root.IsMap(), "simulator config is not a YAML mapping");
  Json kwargs = Json::object();
  if (const YAML::Node tc = root["task_config"]; tc && tc.IsMap()) {
    if (const YAML::Node h = tc["horizon"]) {
      const int horizon = Scalar<int>(h, "task_config.horizon");
      if (horizon > 0) kwargs["horizon"] = horizon;
    }
    if (const YAML::Node drift = tc["drift"]; drift && drift.IsMap()) {
      Json d = Json::object();
      if (drift["target"]) d["target"] = Scalar<std::string>(drift["target"], "task_config.drift.target");
      for (const char* key : {"velocity_x", "velocity_y"}) {
        if (drift[key]) d[key] = Scalar<double>(drift[key], std::string("task_config.drift.") + key);
      }
      kwargs["drift"] = d;
    }
  }
  if (const YAML::Node noise = root["action_noise"]; noise && noise.IsMap()) {
    Json n = Json::object();
    if (noise["type"]) n["type"] = Scalar<std::string>(noise["type"], "action_noise.type");
    for (const char* key : {"sigma", "correlation"}) {
      if (noise[key]) n[key] = Scalar<double>(noise[key], std::string("action_noise.") + key);
    }
    kwargs["action_noise"] = n;
  }
  return JsonLine(Json{{"env_name", task}, {"type", kEnvType}, {"env_kwargs", kwargs}});
}

std::string EnvArgsFromObservations(const std::string& task, const std::vector<double>& drift_velocity) {
  Json kwargs = Json::object();
  if (drift_velocity.size() == 2 && (drift_velocity[0] != 0.0 || drift_velocity[1] != 0.0)) {
    kwargs["drift"] = {{"velocity_x", drift_velocity[0]}, {"velocity_y", drift_velocity[1]}};
  }
  return JsonLine(Json{{"env_name", task}, {"type", kEnvType}, {"env_kwargs", kwargs}});
}

}  // namespace sgad
