#include "common/config/cli.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace sgad {

void LogToStderr() { spdlog::set_default_logger(spdlog::stderr_color_mt("sgad")); }

void AddConfigOptions(CLI::App& app, ConfigOptions* options, const std::string& default_file) {
  options->file = default_file;
  app.add_option("--config", options->file, "YAML config file (strict: unknown keys are errors)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--set", options->overrides,
                 "override a config value after the file, e.g. --set lcm.url=memq:// "
                 "(repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_flag("--print-config", options->print, "print the effective config as YAML and exit");
}

}  // namespace sgad
