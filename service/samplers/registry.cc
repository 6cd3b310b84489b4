#include "service/samplers/registry.h"

#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/check/check.h"
namespace sgad {

const std::vector<SamplerInfo>& SamplerRegistry() {
  // The one list of samplers. Order is the order of --help and of error messages.
  static const std::vector<SamplerInfo> registry = {
      RandomSamplerInfo(),   EmaSamplerInfo(),       CoherenceSamplerInfo(),
      ContrastSamplerInfo(), BidSamplerInfo(),       BidForkSamplerInfo(),
      WarmstartSamplerInfo(),
      SelfGadSamplerInfo(),  SelfGadProximalSamplerInfo(), RtcSamplerInfo(),
  };
  return registry;
}

std::vector<std::string> SamplerNames() {
  std::vector<std::string> names;
  for (const SamplerInfo& info : SamplerRegistry()) names.push_back(info.name);
  return names;
}

const SamplerInfo& FindSampler(const std::string& name) {
  for (const SamplerInfo& info : SamplerRegistry()) {
    if (info.name == name) return info;
  }
  throw std::invalid_argument(
      fmt::format("unknown sampler '{}' (valid: {})", name, fmt::join(SamplerNames(), ", ")));
}

std::unique_ptr<SamplerSettingsBase> MakeSamplerSettings(const std::string& name) {
  return FindSampler(name).make_settings();
}

std::string SamplerHelp() {
  std::string out;
  for (const SamplerInfo& info : SamplerRegistry()) {
    std::vector<std::string> notes;
    if (info.traits.needs_weak) notes.emplace_back("needs a weak_checkpoint");
    if (info.traits.single_sample) notes.emplace_back("num_samples 1");
    if (info.traits.guides) notes.emplace_back("guides denoising");
    if (info.traits.warm_starts) notes.emplace_back("warm-starts denoising");
    internal::YamlWriteArchive defaults;
    info.make_settings()->Visit(defaults);
    std::vector<std::string> keys;
    for (const auto& kv : defaults.node()) {
      keys.push_back(kv.first.Scalar() + "=" + kv.second.Scalar());
    }
    const std::string note =
        notes.empty() ? std::string() : fmt::format(" ({})", fmt::join(notes, ", "));
    out += fmt::format("  {:<10} {}{}\n", info.name, info.summary, note);
    if (!keys.empty()) out += fmt::format("  {:<10} settings: {}\n", "", fmt::join(keys, " "));
  }
  return out;
}

SamplerReport SamplerConfig::Report() const {
  if (settings_ && settings_of_ == name) return settings_->Report();
  return MakeSamplerSettings(name)->Report();
}

void SamplerConfig::VisitSettings(ConfigValidator& a) {
  if (settings_ && settings_of_ == name) {
    settings_->Visit(a);
  } else {
    MakeSamplerSettings(name)->Visit(a);
  }
}

void SamplerConfig::VisitSettings(internal::YamlReadArchive& a) {
  settings_ = MakeSamplerSettings(name);
  settings_of_ = name;
  settings_->Visit(a);
  // Keys of the other samplers are accepted (and range-checked) but not kept.
  for (const SamplerInfo& info : SamplerRegistry()) {
    if (info.name != name) info.make_settings()->Visit(a);
  }
}

void SamplerConfig::VisitSettings(internal::YamlWriteArchive& a) {
  if (settings_ && settings_of_ == name) {
    settings_->Visit(a);
  } else {
    MakeSamplerSettings(name)->Visit(a);
  }
}

}  // namespace sgad
