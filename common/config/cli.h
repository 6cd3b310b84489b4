#pragma once

// Command-line options shared by every executable: --config, --set and --print-config.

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

}  // namespace sgad
