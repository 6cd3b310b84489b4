#pragma once

// Strict, layered configuration: plain structs with in-class defaults, read from YAML.
//
// A config struct lists its fields in a Visit method; the same method drives reading,
// writing and validation:
//
//   struct LcmConfig {
//     std::string url;          ///< LCM provider URL; empty: LCM_DEFAULT_URL, then LCM's default
//     int queue_capacity = 256; ///< messages buffered per subscription
//     template <typename Archive>
//     void Visit(Archive& a) {
//       a.Field("url", url);
//       a.Field("queue_capacity", queue_capacity, AtLeast(1));
//     }
//   };
//
// Loading is layered: the struct's defaults, then a YAML file, then "a.b=value"
// overrides. It is strict: an unknown key, a wrong type or an out-of-range value throws
// ConfigError naming the key's full path and where the value came from.
//
// Supported field types: bool, int, int64_t, double, std::string, std::vector of those,
// nested config structs and std::vector of config structs.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace sgad {

/// Bad configuration input. The message names the source (file or --set), the key's
/// full path and what was wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Inclusive bounds on a numeric config value; unset ends are open.
template <typename T>
struct Bounds {
  std::optional<T> lo;  ///< smallest allowed value
  std::optional<T> hi;  ///< largest allowed value
};

/// The value must be >= lo.
template <typename T>
Bounds<T> AtLeast(T lo) { return Bounds<T>{lo, std::nullopt}; }
/// The value must be <= hi.
template <typename T>
Bounds<T> AtMost(T hi) { return Bounds<T>{std::nullopt, hi}; }
/// The value must lie in [lo, hi].
template <typename T>
Bounds<T> InRange(T lo, T hi) { return Bounds<T>{lo, hi}; }

/// The string value must be one of these choices.
struct OneOf {
  /// Allows exactly `c`, e.g. OneOf({"ddpm", "ddim"}).
  OneOf(std::initializer_list<std::string> c) : choices(c) {}
  /// Allows exactly `c`, e.g. the names of a registry.
  explicit OneOf(std::vector<std::string> c) : choices(std::move(c)) {}
  std::vector<std::string> choices;  ///< the allowed values
};

namespace internal {

/// An archive that accepts any Field() call; only used to detect config structs.
struct VisitProbe {
  template <typename... Args>
  void Field(const char*, Args&&...) {}
};

/// True for types with a `template <class A> void Visit(A&)` member.
template <typename T, typename = void>
struct IsConfigStruct : std::false_type {};
template <typename T>
struct IsConfigStruct<T, std::void_t<decltype(std::declval<T&>().Visit(
                             std::declval<VisitProbe&>()))>> : std::true_type {};

/// Where each part of a merged YAML document came from: the file, or an override.
class ConfigSources {
 public:
  /// `file` is the YAML file's path, or empty when only defaults were used.
  explicit ConfigSources(std::string file = {}) : file_(std::move(file)) {}
  /// Records that the subtree at `path` was set by `override_text` ("a.b=v").
  void AddOverride(std::string path, std::string override_text);
  /// The source of the value at `path`, e.g. "configs/x.yaml" or "--set a.b=v".
  std::string SourceOf(const std::string& path) const;

 private:
  std::string file_;
  std::vector<std::pair<std::string, std::string>> overrides_;
};

/// Formats a ConfigError message: "<source>: key '<path>': <what>".
[[noreturn]] void ThrowConfigError(const ConfigSources* sources, const std::string& path,
                                   const std::string& what);

/// Joins a parent path and a key: ("a.b", "c") -> "a.b.c".
std::string JoinPath(const std::string& parent, const std::string& key);

/// Converts a YAML scalar to a bool/int/int64/double/string, or throws ConfigError.
void ReadScalar(const YAML::Node& node, bool& out, const ConfigSources* s, const std::string& path);
void ReadScalar(const YAML::Node& node, int& out, const ConfigSources* s, const std::string& path);
void ReadScalar(const YAML::Node& node, int64_t& out, const ConfigSources* s,
                const std::string& path);
void ReadScalar(const YAML::Node& node, double& out, const ConfigSources* s,
                const std::string& path);
void ReadScalar(const YAML::Node& node, std::string& out, const ConfigSources* s,
                const std::string& path);

/// Formats a scalar for YAML output; doubles use the shortest exact representation.
std::string FormatScalar(bool v);
std::string FormatScalar(int v);
std::string FormatScalar(int64_t v);
std::string FormatScalar(double v);
std::string FormatScalar(const std::string& v);

}  // namespace internal

/// Checks bounds and choices of an in-memory config (no YAML involved). Used after
/// loading and by code that builds configs programmatically.
class ConfigValidator {
 public:
  /// `path` prefixes every key named in errors.
  explicit ConfigValidator(std::string path = {}) : path_(std::move(path)) {}

  /// Visits a field without constraints.
  template <typename T>
  void Field(const char* name, T& value) {
    if constexpr (internal::IsConfigStruct<T>::value) {
      ConfigValidator child(internal::JoinPath(path_, name));
      value.Visit(child);
    }
  }
  /// Validates each element of a vector of config structs.
  template <typename T>
  void Field(const char* name, std::vector<T>& value) {
    for (size_t i = 0; i < value.size(); ++i) {
      Field((std::string(name) + "[" + std::to_string(i) + "]").c_str(), value[i]);
    }
  }
  /// Checks a numeric field against its bounds.
  template <typename T>
  void Field(const char* name, T& value, const Bounds<T>& b) {
    if ((b.lo && value < *b.lo) || (b.hi && value > *b.hi)) {
      internal::ThrowConfigError(nullptr, internal::JoinPath(path_, name),
                                 "value " + internal::FormatScalar(value) + " is out of range " +
                                     DescribeBounds(b));
    }
  }
  /// Checks every element of a numeric vector field against its bounds.
  template <typename T>
  void Field(const char* name, std::vector<T>& value, const Bounds<T>& b) {
    for (size_t i = 0; i < value.size(); ++i) {
      Field((std::string(name) + "[" + std::to_string(i) + "]").c_str(), value[i], b);
    }
  }
  /// Checks a string field against its allowed choices.
  void Field(const char* name, std::string& value, const OneOf& c);

  /// Describes bounds for messages, e.g. "[0, 1]" or ">= 1".
  template <typename T>
  static std::string DescribeBounds(const Bounds<T>& b) {
    if (b.lo && b.hi) {
      return "[" + internal::FormatScalar(*b.lo) + ", " + internal::FormatScalar(*b.hi) + "]";
    }
    if (b.lo) return ">= " + internal::FormatScalar(*b.lo);
    if (b.hi) return "<= " + internal::FormatScalar(*b.hi);
    return "(unbounded)";
  }

 private:
  std::string path_;
};

namespace internal {

/// Reads a YAML mapping into a config struct, strictly. Not thread-safe; one per read.
class YamlReadArchive {
 public:
  /// `node` must be a map or null; `path` is its key path, `sources` outlives this.
  YamlReadArchive(YAML::Node node, std::string path, const ConfigSources* sources);

  /// Reads field `name` into `value` if present; keeps the default otherwise.
  template <typename T>
  void Field(const char* name, T& value) {
    YAML::Node child = Take(name);
    if (child) Read(child, value, JoinPath(path_, name));
  }
  /// Reads and bounds-checks a numeric field (or vector of numbers).
  template <typename T, typename B>
  void Field(const char* name, T& value, const Bounds<B>& b) {
    Field(name, value);
    try {
      ConfigValidator(path_).Field(name, value, b);
    } catch (const ConfigError& e) {
      ThrowConfigError(sources_, JoinPath(path_, name), StripPrefix(e.what()));
    }
  }
  /// Reads a string field that must be one of `c.choices`.
  void Field(const char* name, std::string& value, const OneOf& c);

  /// Throws ConfigError if the map holds keys no Field() asked for.
  void Finish() const;

 private:
  YAML::Node Take(const char* name);
  static std::string StripPrefix(const std::string& what);

  template <typename T>
  void Read(const YAML::Node& node, T& value, const std::string& path) {
    if constexpr (IsConfigStruct<T>::value) {
      if (!node.IsMap() && !node.IsNull()) {
        ThrowConfigError(sources_, path, "expected a mapping of keys");
      }
      YamlReadArchive child(node, path, sources_);
      value.Visit(child);
      child.Finish();
    } else {
      if (!node.IsScalar()) ThrowConfigError(sources_, path, "expected a single value");
      ReadScalar(node, value, sources_, path);
    }
  }
  template <typename T>
  void Read(const YAML::Node& node, std::vector<T>& value, const std::string& path) {
    if (!node.IsSequence()) ThrowConfigError(sources_, path, "expected a list");
    std::vector<T> out(node.size());
    for (size_t i = 0; i < node.size(); ++i) {
      Read(node[i], out[i], path + "[" + std::to_string(i) + "]");
    }
    value = std::move(out);
  }

  YAML::Node node_;
  std::string path_;
  const ConfigSources* sources_;  // non-owning
  std::vector<std::string> taken_;
};

/// Writes a config struct into a YAML node. Not thread-safe; one per write.
class YamlWriteArchive {
 public:
  /// Writes field `name` (constraints are ignored when writing).
  template <typename T, typename... Constraint>
  void Field(const char* name, T& value, const Constraint&...) {
    node_[name] = Write(value);
  }
  /// The YAML mapping written so far.
  const YAML::Node& node() const { return node_; }

 private:
  template <typename T>
  static YAML::Node Write(const T& value) {
    if constexpr (IsConfigStruct<T>::value) {
      YamlWriteArchive child;
      const_cast<T&>(value).Visit(child);
      return child.node_;
    } else {
      return YAML::Node(FormatScalar(value));
    }
  }
  template <typename T>
  static YAML::Node Write(const std::vector<T>& value) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const T& v : value) seq.push_back(Write(v));
    return seq;
  }

  YAML::Node node_{YAML::NodeType::Map};
};

/// Parses "a.b=value" and merges it into `root`, recording its source.
void ApplyOverride(YAML::Node& root, const std::string& text, ConfigSources& sources);
/// Loads a YAML file (or an empty map for an empty path); throws ConfigError on failure.
YAML::Node LoadYamlFile(const std::string& file);
/// Serializes a YAML node as block-style YAML text.
std::string EmitYaml(const YAML::Node& node);

/// Reads a T from `root` strictly (unknown keys, bad values and bounds are errors naming
/// their source in `sources`). Throws ConfigError. Thread-safe (no shared state).
template <typename T>
T ReadConfig(const YAML::Node& root, const ConfigSources* sources) {
  T config;
  YamlReadArchive archive(root, "", sources);
  config.Visit(archive);
  archive.Finish();
  return config;
}

}  // namespace internal

/// Loads a config: T's defaults, then `file` (if not empty), then each "a.b=value" of
/// `overrides` in order. Throws ConfigError naming the key path and its source.
/// Thread-safe (no shared state).
template <typename T>
T LoadConfig(const std::string& file, const std::vector<std::string>& overrides = {}) {
  internal::ConfigSources sources(file);
  YAML::Node root = internal::LoadYamlFile(file);
  for (const std::string& o : overrides) internal::ApplyOverride(root, o, sources);
  return internal::ReadConfig<T>(root, &sources);
}

/// Parses a config from YAML text; `source_name` names it in errors. Thread-safe.
template <typename T>
T ParseConfig(const std::string& yaml_text, const std::string& source_name = "<string>") {
  internal::ConfigSources sources(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ": invalid YAML: " + e.what());
  }
  return internal::ReadConfig<T>(root, &sources);
}

/// The config as YAML text, every field included. Thread-safe.
template <typename T>
std::string ConfigToYaml(const T& config) {
  internal::YamlWriteArchive archive;
  const_cast<T&>(config).Visit(archive);
  return internal::EmitYaml(archive.node());
}

/// `config` with "a.b=value" overrides applied, read back strictly (as LoadConfig does;
/// errors name the override). Thread-safe.
template <typename T>
T WithOverrides(const T& config, const std::vector<std::string>& overrides) {
  internal::ConfigSources sources("<current config>");
  internal::YamlWriteArchive writer;
  const_cast<T&>(config).Visit(writer);
  YAML::Node root = YAML::Clone(writer.node());
  for (const std::string& o : overrides) internal::ApplyOverride(root, o, sources);
  return internal::ReadConfig<T>(root, &sources);
}

/// Checks the bounds and choices of a config built in code; throws ConfigError.
template <typename T>
void ValidateConfig(const T& config) {
  ConfigValidator v;
  const_cast<T&>(config).Visit(v);
}

}  // namespace sgad
