#include "logger/env_args.h"

#include <initializer_list>
#include <string>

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

/// The keys of the map `node` that are present, as JSON: `text_key` as a string and each
/// of `number_keys` as a number; throws naming "<path>.<key>" for a value that does not
/// convert.
Json Fields(const YAML::Node& node, const std::string& path, const char* text_key,
            std::initializer_list<const char*> number_keys) {
  Json out = Json::object();
  if (node[text_key]) out[text_key] = Scalar<std::string>(node[text_key], path + "." + text_key);
  for (const char* key : number_keys) {
    if (node[key]) out[key] = Scalar<double>(node[key], path + "." + key);
  }
  return out;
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
    if (const YAML::Node control = tc["control"]) {
      const std::string c = Scalar<std::string>(control, "task_config.control");
      if (!c.empty()) kwargs["control"] = c;
    }
    if (const YAML::Node drift = tc["drift"]; drift && drift.IsMap()) {
      kwargs["drift"] = Fields(drift, "task_config.drift", "target", {"velocity_x", "velocity_y"});
    }
  }
  if (const YAML::Node noise = root["action_noise"]; noise && noise.IsMap()) {
    kwargs["action_noise"] = Fields(noise, "action_noise", "type", {"sigma", "correlation"});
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
