#pragma once

// Command-line options shared by every executable: --config, --set and --print-config.

#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/config/config.h"

namespace sgad {

/// The config-related command-line options of one executable.
struct ConfigOptions {
  std::string file;                    ///< --config: YAML file; empty for defaults only
  std::vector<std::string> overrides;  ///< --set a.b=value, applied in order after the file
  bool print = false;                  ///< --print-config: print the effective config, exit
};

/// Adds --config FILE, --set KEY=VALUE (repeatable) and --print-config to `app`.
/// `default_file` is used when --config is not given (empty: defaults only).
/// `options` must outlive app.parse(). Not thread-safe.
void AddConfigOptions(CLI::App& app, ConfigOptions* options,
                      const std::string& default_file = {});

/// Sends spdlog's default logger to stderr, so stdout stays for results (JSON lines,
/// tables). Call first in main(). Not thread-safe.
void LogToStderr();

/// Loads the config named by the options (see LoadConfig). Throws ConfigError.
template <typename T>
T LoadConfig(const ConfigOptions& options) {
  return LoadConfig<T>(options.file, options.overrides);
}

/// Loads the config; with --print-config prints it as YAML to `out` and returns true
/// (the caller then exits 0). Throws ConfigError on bad input.
template <typename T>
bool LoadConfigOrPrint(const ConfigOptions& options, T* config, std::ostream& out = std::cout) {
  *config = LoadConfig<T>(options);
  if (options.print) {
    out << ConfigToYaml(*config);
    return true;
  }
  return false;
}

/// The start every sgad executable shares: logs go to stderr, a CLI::App carries
/// --config, --set and --print-config, and Run() parses the command line and runs the
/// tool's body, turning an escaping exception into "<name>: <what>" on stderr and the
/// tool's own error exit code. Construct one at the top of main(). Not thread-safe.
class Tool {
 public:
  /// `name` prefixes error messages (e.g. "sgad-sim"); `description` heads --help;
  /// `error_code` is returned when the body throws; `default_file` as for AddConfigOptions.
  Tool(std::string name, const std::string& description, int error_code,
       const std::string& default_file = {});

  /// The command line, for the tool's own options and subcommands.
  CLI::App& app() { return app_; }
  /// The parsed --config/--set/--print-config options (filled by Run()).
  ConfigOptions& options() { return options_; }

  /// Parses argv (--help and parse errors return CLI11's exit code), then returns
  /// body()'s exit code, or prints "<name>: <what>" and returns the error code when it
  /// throws a std::exception.
  int Run(int argc, char** argv, const std::function<int()>& body);

 private:
  std::string name_;
  int error_code_;
  CLI::App app_;
  ConfigOptions options_;
};

namespace internal {
/// Sets the node that SIGINT/SIGTERM stop (nullptr: none). Used by RunUntilSignal.
void SetStopTarget(void* node, void (*stop)(void*));
}  // namespace internal

/// Runs `node.Run()` with SIGINT and SIGTERM calling `node.Stop()`, and returns what it
/// returns. One node at a time per process; call from the main thread.
template <typename Node>
decltype(auto) RunUntilSignal(Node& node) {
  struct Clear {
    ~Clear() { internal::SetStopTarget(nullptr, nullptr); }
  };
  internal::SetStopTarget(&node, [](void* n) { static_cast<Node*>(n)->Stop(); });
  const Clear clear;
  return node.Run();
}

}  // namespace sgad
