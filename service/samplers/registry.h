#pragma once

// The registry of inference-time samplers: one list (registry.cc) of every sampler, its
// static properties, its settings and how to make it. Configuration, the policy service,
// the rollout runner, the benchmarks and --help take names and properties from here.
//
// Adding a sampler: its settings struct in sampler_settings.h, a file <name>_sampler.cc in
// this folder with its plug-in and its SamplerInfo function (declared below), one line in
// registry.cc, one source in CMakeLists.txt. The registry test then constructs and runs it.

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "service/samplers/sampler.h"
#include "service/samplers/sampler_config.h"
#include "service/samplers/sampler_settings.h"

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

/// Flags of SamplerTraits, combined with `|` in MakeSamplerInfo.
enum SamplerTraitFlag : unsigned {
  kNoTraits = 0,            ///< none of the below
  kNeedsWeak = 1u << 0,     ///< SamplerTraits::needs_weak
  kSingleSample = 1u << 1,  ///< SamplerTraits::single_sample
  kGuides = 1u << 2,        ///< SamplerTraits::guides
  kWarmStarts = 1u << 3,    ///< SamplerTraits::warm_starts
};

/// Makes the SamplerInfo of a sampler whose settings are `Settings` and whose selection is
/// `Plugin` (constructible from a SamplerConfig); `traits` combines SamplerTraitFlag
/// values, `bench_samples` are the sample counts `sgad-bench sampler` measures, and
/// `defaults` the settings a config starts from (two names may share a settings type with
/// different defaults).
template <typename Settings, typename Plugin>
SamplerInfo MakeSamplerInfo(std::string name, std::string summary, unsigned traits,
                            std::vector<int> bench_samples, Settings defaults = Settings()) {
  SamplerInfo info;
  info.name = std::move(name);
  info.summary = std::move(summary);
  info.traits.needs_weak = (traits & kNeedsWeak) != 0;
  info.traits.single_sample = (traits & kSingleSample) != 0;
  info.traits.guides = (traits & kGuides) != 0;
  info.traits.warm_starts = (traits & kWarmStarts) != 0;
  info.bench_samples = std::move(bench_samples);
  info.make_settings = [defaults] {
    return std::unique_ptr<SamplerSettingsBase>(
        std::make_unique<SamplerSettingsHolder<Settings>>(defaults));
  };
  info.make = [](const SamplerConfig& config) {
    return std::unique_ptr<SamplerPlugin>(std::make_unique<Plugin>(config));
  };
  return info;
}

/// A plug-in configured by settings of type `Settings`, copied from the config at
/// construction. Settings with a coherence decay (CoherenceDecaySetting) make it the
/// DistanceDecay. Const methods are thread-safe.
template <typename Settings>
class PluginWithSettings : public SamplerPlugin {
 public:
  /// Reads the named sampler's settings from `config`; throws std::invalid_argument if
  /// they are not a `Settings`.
  explicit PluginWithSettings(const SamplerConfig& config)
      : settings_(config.settings<Settings>()) {}
  double DistanceDecay() const override {
    if constexpr (std::is_base_of_v<CoherenceDecaySetting, Settings>) {
      return settings_.coherence_decay;
    } else {
      return SamplerPlugin::DistanceDecay();
    }
  }

 protected:
  const Settings settings_;  ///< the settings, fixed at construction
};

/// The registry entry of each sampler, defined in its <name>_sampler.cc.
SamplerInfo RandomSamplerInfo();
SamplerInfo EmaSamplerInfo();        ///< see RandomSamplerInfo
SamplerInfo CoherenceSamplerInfo();  ///< see RandomSamplerInfo
SamplerInfo ContrastSamplerInfo();   ///< see RandomSamplerInfo
SamplerInfo BidSamplerInfo();        ///< see RandomSamplerInfo
SamplerInfo BidForkSamplerInfo();    ///< see RandomSamplerInfo
SamplerInfo WarmstartSamplerInfo();  ///< see RandomSamplerInfo
SamplerInfo RtcSamplerInfo();        ///< see RandomSamplerInfo
SamplerInfo SelfGadSamplerInfo();    ///< see RandomSamplerInfo
SamplerInfo SelfGadProximalSamplerInfo();  ///< see RandomSamplerInfo

/// Every registered sampler, in registry order. Thread-safe.
const std::vector<SamplerInfo>& SamplerRegistry();

/// The registered sampler `name`. Throws std::invalid_argument naming the valid names for
/// an unknown one. Thread-safe.
const SamplerInfo& FindSampler(const std::string& name);

/// One line per sampler, "name: summary (needs a weak policy, ...)", for --help.
std::string SamplerHelp();

}  // namespace sgad
