// sgad-logger: records every sgad channel into robomimic-style HDF5 until SIGINT/SIGTERM.

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "logger/logger_node.h"

namespace {
sgad::LoggerNode* g_node = nullptr;  // non-owning, for the signal handler
void OnSignal(int) {
  if (g_node) g_node->Stop();
}
}  // namespace

int main(int argc, char** argv) {
  sgad::LogToStderr();
  CLI::App app("sgad-logger: records a session into robomimic-style HDF5 (and an LCM event log)");
  sgad::ConfigOptions options;
  sgad::AddConfigOptions(app, &options);
  std::string out, lcm_log;
  app.add_option("--out", out, "HDF5 output (overrides config 'out')");
  app.add_option("--lcm-log", lcm_log, "also write an LCM event log (overrides config 'lcm_log')");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!out.empty()) options.overrides.push_back("out=" + out);
    if (!lcm_log.empty()) options.overrides.push_back("lcm_log=" + lcm_log);
    sgad::LoggerConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    sgad::Transport transport(config.lcm);
    sgad::LoggerNode node(config, transport, sgad::ConfigToYaml(config));
    g_node = &node;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    spdlog::info("sgad-logger: recording {} at {}", config.out, transport.url());
    node.Run();
    g_node = nullptr;
    spdlog::info("sgad-logger: {} episodes in {}", node.episodes_written(), config.out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sgad-logger: " << e.what() << "\n";
    return 2;
  }
}
