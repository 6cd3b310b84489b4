#include "common/config/cli.h"

#include <csignal>
#include <utility>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace sgad {
namespace {
void* g_stop_node = nullptr;             // non-owning, for the signal handler
void (*g_stop_fn)(void*) = nullptr;      // stops g_stop_node
void OnStopSignal(int) {
  if (g_stop_node && g_stop_fn) g_stop_fn(g_stop_node);
}
}  // namespace

namespace internal {
void SetStopTarget(void* node, void (*stop)(void*)) {
  g_stop_node = node;
  g_stop_fn = stop;
  if (node) {
    std::signal(SIGINT, OnStopSignal);
    std::signal(SIGTERM, OnStopSignal);
  }
}
}  // namespace internal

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


Tool::Tool(std::string name, const std::string& description, int error_code,
           const std::string& default_file)
    : name_(std::move(name)), error_code_(error_code), app_(description) {
  LogToStderr();
  AddConfigOptions(app_, &options_, default_file);
}

int Tool::Run(int argc, char** argv, const std::function<int()>& body) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app_.exit(e);
  }
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << name_ << ": " << e.what() << "\n";
    return error_code_;
  }
}

}  // namespace sgad
