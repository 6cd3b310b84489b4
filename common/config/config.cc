#include "common/config/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace sgad {
namespace internal {

void ConfigSources::AddOverride(std::string path, std::string override_text) {
  overrides_.emplace_back(std::move(path), std::move(override_text));
}

std::string ConfigSources::SourceOf(const std::string& path) const {
  // The last override covering `path` (itself or an ancestor) wins, as when merging.
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    const std::string& p = it->first;
    if (path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                      (path[p.size()] == '.' || path[p.size()] == '['))) {
      return "--set " + it->second;
    }
  }
  return file_.empty() ? std::string("<defaults>") : file_;
}

void ThrowConfigError(const ConfigSources* sources, const std::string& path,
                      const std::string& what) {
  const std::string source = sources ? sources->SourceOf(path) : std::string("<config>");
  throw ConfigError(fmt::format("{}: key '{}': {}", source, path, what));
}

std::string JoinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

namespace {

template <typename T>
void Convert(const YAML::Node& node, T& out, const char* expected, const ConfigSources* s,
             const std::string& path) {
  try {
    out = node.as<T>();
  } catch (const YAML::Exception&) {
    ThrowConfigError(s, path, fmt::format("expected {}, got '{}'", expected, node.Scalar()));
  }
}

}  // namespace

void ReadScalar(const YAML::Node& node, bool& out, const ConfigSources* s,
                const std::string& path) {
  Convert(node, out, "true or false", s, path);
}
void ReadScalar(const YAML::Node& node, int& out, const ConfigSources* s,
                const std::string& path) {
  Convert(node, out, "an integer", s, path);
}
void ReadScalar(const YAML::Node& node, int64_t& out, const ConfigSources* s,
                const std::string& path) {
  Convert(node, out, "an integer", s, path);
}
void ReadScalar(const YAML::Node& node, double& out, const ConfigSources* s,
                const std::string& path) {
  Convert(node, out, "a number", s, path);
  if (!std::isfinite(out)) ThrowConfigError(s, path, "expected a finite number, got '" +
                                                         node.Scalar() + "'");
}
void ReadScalar(const YAML::Node& node, std::string& out, const ConfigSources*,
                const std::string&) {
  out = node.Scalar();
}

std::string FormatScalar(bool v) { return v ? "true" : "false"; }
std::string FormatScalar(int v) { return std::to_string(v); }
std::string FormatScalar(int64_t v) { return std::to_string(v); }
std::string FormatScalar(double v) {
  std::string s = fmt::format("{}", v);
  // Keep doubles recognisable as numbers with a fractional part, e.g. "1.0" not "1".
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
std::string FormatScalar(const std::string& v) { return v; }

YamlReadArchive::YamlReadArchive(YAML::Node node, std::string path,
                                 const ConfigSources* sources)
    : node_(std::move(node)), path_(std::move(path)), sources_(sources) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    ThrowConfigError(sources_, path_.empty() ? "<root>" : path_, "expected a mapping of keys");
  }
}

YAML::Node YamlReadArchive::Take(const char* name) {
  taken_.emplace_back(name);
  if (!node_ || node_.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node child = node_[name];
  return child;
}

void YamlReadArchive::Field(const char* name, std::string& value, const OneOf& c) {
  Field(name, value);
  if (std::find(c.choices.begin(), c.choices.end(), value) == c.choices.end()) {
    ThrowConfigError(sources_, JoinPath(path_, name),
                     fmt::format("'{}' is not one of: {}", value, fmt::join(c.choices, ", ")));
  }
}

std::string YamlReadArchive::StripPrefix(const std::string& what) {
  // Validator messages read "<config>: key 'x': <what>"; keep only <what>.
  const std::string marker = "': ";
  const size_t pos = what.find(marker);
  return pos == std::string::npos ? what : what.substr(pos + marker.size());
}

void YamlReadArchive::Finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (std::find(taken_.begin(), taken_.end(), key) == taken_.end()) {
      std::vector<std::string> valid = taken_;
      std::sort(valid.begin(), valid.end());
      ThrowConfigError(sources_, JoinPath(path_, key),
                       fmt::format("unknown key (valid keys{}: {})",
                                   path_.empty() ? "" : " under '" + path_ + "'",
                                   fmt::join(valid, ", ")));
    }
  }
}

void ApplyOverride(YAML::Node& root, const std::string& text, ConfigSources& sources) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(fmt::format("--set {}: expected key.path=value", text));
  }
  const std::string path = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty() || k.find_first_of("[]{}:, ") != std::string::npos) {
      throw ConfigError(fmt::format("--set {}: invalid key path '{}'", text, path));
    }
    keys.push_back(k);
  }
  if (keys.empty() || path.back() == '.') {
    throw ConfigError(fmt::format("--set {}: invalid key path '{}'", text, path));
  }
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("--set {}: invalid value: {}", text, e.what()));
  }
  if (!value || value.IsNull()) value = YAML::Node(value_text);

  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;  // NB: YAML::Node assignment copies values; use reset() to rebind
  std::string walked;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    walked = JoinPath(walked, keys[i]);
    YAML::Node next = cur[keys[i]];
    if (!next || next.IsNull()) {
      cur[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[keys[i]];
    } else if (!next.IsMap()) {
      throw ConfigError(fmt::format("--set {}: key '{}' holds a value, not a mapping", text,
                                    walked));
    }
    cur.reset(next);
  }
  cur[keys.back()] = value;
  sources.AddOverride(path, text);
}

YAML::Node LoadYamlFile(const std::string& file) {
  if (file.empty()) return YAML::Node(YAML::NodeType::Map);
  std::ifstream in(file);
  if (!in) throw ConfigError(fmt::format("{}: cannot open config file", file));
  try {
    YAML::Node root = YAML::Load(in);
    if (!root || root.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) throw ConfigError(fmt::format("{}: expected a mapping of keys", file));
    return root;
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: invalid YAML: {}", file, e.what()));
  }
}

std::string EmitYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return std::string(out.c_str()) + "\n";
}

}  // namespace internal

void ConfigValidator::Field(const char* name, std::string& value, const OneOf& c) {
  if (std::find(c.choices.begin(), c.choices.end(), value) == c.choices.end()) {
    internal::ThrowConfigError(
        nullptr, internal::JoinPath(path_, name),
        fmt::format("'{}' is not one of: {}", value, fmt::join(c.choices, ", ")));
  }
}

}  // namespace sgad
