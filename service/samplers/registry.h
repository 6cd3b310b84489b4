#pragma once

// The registry of inference-time samplers: one list (registry.cc) of every sampler, its
// static properties, its settings and how to make it. Configuration, the policy service,
// the rollout runner, the benchmarks and --help take names and properties from here.
//
// Adding a sampler: a file pair <name>_sampler.{h,cc} in this folder with its settings
// struct and a SamplerInfo function, one line in registry.cc, one source in CMakeLists.txt.
// The registry test then constructs and runs it.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "service/samplers/sampler.h"
#include "service/samplers/sampler_config.h"

namespace sgad {

/// One registered sampler. Immutable after registration; thread-safe to read.
struct SamplerInfo {
  std::string name;      ///< config name (server.sampler.name)
  std::string summary;   ///< one line for --help and the docs
  SamplerTraits traits;  ///< what it needs and how it draws
  std::vector<int> bench_samples;  ///< the sample counts N `sgad-bench sampler` measures
  /// Its default settings.
  std::function<std::unique_ptr<SamplerSettingsBase>()> make_settings;
  /// Its selection, configured by `config` (whose name is this sampler's). Throws
  /// std::invalid_argument for settings that cannot work.
  std::function<std::unique_ptr<SamplerPlugin>(const SamplerConfig& config)> make;
};

/// Makes the SamplerInfo of a sampler whose settings are `Settings` and whose selection is
/// `Plugin` (constructible from a SamplerConfig).
template <typename Settings, typename Plugin>
SamplerInfo MakeSamplerInfo(std::string name, std::string summary, SamplerTraits traits) {
  SamplerInfo info;
  info.name = std::move(name);
  info.summary = std::move(summary);
  info.traits = traits;
  info.make_settings = [] {
    return std::unique_ptr<SamplerSettingsBase>(std::make_unique<SamplerSettingsHolder<Settings>>());
  };
  info.make = [](const SamplerConfig& config) {
    return std::unique_ptr<SamplerPlugin>(std::make_unique<Plugin>(config));
  };
  return info;
}

/// Every registered sampler, in registry order. Thread-safe.
const std::vector<SamplerInfo>& SamplerRegistry();

/// The registered sampler `name`. Throws std::invalid_argument naming the valid names for
/// an unknown one. Thread-safe.
const SamplerInfo& FindSampler(const std::string& name);

/// One line per sampler, "name: summary (needs a weak policy, ...)", for --help.
std::string SamplerHelp();

}  // namespace sgad
