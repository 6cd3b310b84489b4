#pragma once

// Which inference-time sampler chooses the executed chunk, and its settings, as a strict
// config struct (common/config/config.h).
//
// The keys are flat, under one block:
//
//   server.sampler.name=selfgad  server.sampler.num_samples=4  server.sampler.beta=40
//
// `name` and `num_samples` are common to every sampler; every other key belongs to the
// settings struct of one or more samplers (service/samplers/registry.cc lists them). Only
// the named sampler's settings are kept and printed; a key of another registered sampler
// is accepted, range-checked and ignored (so switching `name` on top of a config file
// never fails), and a key of no sampler is an error that lists the valid ones.

#include <memory>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include "common/check/check.h"
#include "common/config/config.h"

namespace sgad {

/// What a sampler reports about its settings in every chunk it chooses (0: unused).
struct SamplerReport {
  double beta = 0.0;        ///< guidance scale (Self-GAD only)
  double ema_lambda = 0.0;  ///< temporal ensembling weight of the prior (ema only)
  double decay = 0.0;       ///< the weight decay the sampler used: guidance or coherence decay
};

/// Type-erased settings of one sampler (a config struct with Visit and Report). Not
/// thread-safe to modify; const access is thread-safe.
class SamplerSettingsBase {
 public:
  virtual ~SamplerSettingsBase() = default;
  /// A deep copy.
  virtual std::unique_ptr<SamplerSettingsBase> Clone() const = 0;
  /// The settings' fields, for validation, reading and writing.
  virtual void Visit(ConfigValidator& a) = 0;
  virtual void Visit(internal::YamlReadArchive& a) = 0;   ///< see above
  virtual void Visit(internal::YamlWriteArchive& a) = 0;  ///< see above
  /// What the sampler reports of these settings.
  virtual SamplerReport Report() const = 0;
  /// The settings struct's type.
  virtual const std::type_info& type() const = 0;
};

/// The settings struct `T` behind SamplerSettingsBase. `T` has Visit(Archive&) and
/// `SamplerReport Report() const`.
template <typename T>
class SamplerSettingsHolder final : public SamplerSettingsBase {
 public:
  /// Holds a copy of `value`.
  explicit SamplerSettingsHolder(T value = T()) : value_(std::move(value)) {}
  std::unique_ptr<SamplerSettingsBase> Clone() const override {
    return std::make_unique<SamplerSettingsHolder<T>>(value_);
  }
  void Visit(ConfigValidator& a) override { value_.Visit(a); }
  void Visit(internal::YamlReadArchive& a) override { value_.Visit(a); }
  void Visit(internal::YamlWriteArchive& a) override { value_.Visit(a); }
  SamplerReport Report() const override { return value_.Report(); }
  const std::type_info& type() const override { return typeid(T); }
  /// The settings.
  T& value() { return value_; }
  const T& value() const { return value_; }  ///< see above

 private:
  T value_;
};

/// The names of the registered samplers, in registry order (service/samplers/registry.cc).
std::vector<std::string> SamplerNames();
/// Default settings of the registered sampler `name`; throws std::invalid_argument naming
/// the valid names for an unknown one.
std::unique_ptr<SamplerSettingsBase> MakeSamplerSettings(const std::string& name);

/// Which sampler chooses chunks, how many candidates it draws, and its own settings.
/// Copyable; const access is thread-safe.
struct SamplerConfig {
  /// A registered sampler name (SamplerNames()), e.g. random, coherence or selfgad.
  std::string name = "random";
  /// N: candidates drawn per decision (of each policy, for samplers with a weak policy).
  int num_samples = 1;

  SamplerConfig() = default;
  /// The sampler `name` with N = `num_samples` and its default settings.
  explicit SamplerConfig(std::string sampler_name, int samples = 1)
      : name(std::move(sampler_name)), num_samples(samples) {}
  SamplerConfig(const SamplerConfig& o)
      : name(o.name), num_samples(o.num_samples),
        settings_(o.settings_ ? o.settings_->Clone() : nullptr), settings_of_(o.settings_of_) {}
  SamplerConfig(SamplerConfig&&) noexcept = default;
  SamplerConfig& operator=(const SamplerConfig& o) {
    if (this != &o) *this = SamplerConfig(o);
    return *this;
  }
  SamplerConfig& operator=(SamplerConfig&&) noexcept = default;

  /// The named sampler's settings, of type `T` (e.g. SelfGadSettings) for writing; made
  /// from the defaults when `name` changed since they were last set. Throws
  /// std::invalid_argument if `name`'s settings are not a `T`.
  template <typename T>
  T& settings() {
    if (!settings_ || settings_of_ != name) {
      settings_ = MakeSamplerSettings(name);
      settings_of_ = name;
    }
    auto* held = dynamic_cast<SamplerSettingsHolder<T>*>(settings_.get());
    SGAD_THROW_UNLESS(held, "sampler '" + name + "' has no settings of type " + typeid(T).name());
    return held->value();
  }
  /// The named sampler's settings, read-only: its defaults if none were set. Throws
  /// std::invalid_argument if `name`'s settings are not a `T`.
  template <typename T>
  T settings() const {
    if (settings_ && settings_of_ == name) {
      auto* held = dynamic_cast<const SamplerSettingsHolder<T>*>(settings_.get());
      SGAD_THROW_UNLESS(held, "sampler '" + name + "' has no settings of type " + typeid(T).name());
      return held->value();
    }
    SamplerConfig fresh(name, num_samples);
    return fresh.settings<T>();
  }
  /// What the named sampler reports of its settings.
  SamplerReport Report() const;

  /// Lists the fields for config loading: name, num_samples, then the named sampler's.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("name", name, OneOf(SamplerNames()));
    a.Field("num_samples", num_samples, InRange(1, 1024));
    VisitSettings(a);
  }

 private:
  void VisitSettings(ConfigValidator& a);
  void VisitSettings(internal::YamlReadArchive& a);
  void VisitSettings(internal::YamlWriteArchive& a);
  template <typename Archive>
  void VisitSettings(Archive&) {}  // probes that only detect config structs

  std::unique_ptr<SamplerSettingsBase> settings_;  // the settings of sampler `settings_of_`
  std::string settings_of_;
};

}  // namespace sgad
