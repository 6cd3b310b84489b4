// sgad-logger: records every sgad channel into robomimic-style HDF5 until SIGINT/SIGTERM.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "logger/logger_node.h"

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-logger",
                  "sgad-logger: records a session into robomimic-style HDF5 (and an LCM event log)", 2);
  CLI::App& app = tool.app();
  sgad::ConfigOptions& options = tool.options();
  std::string out, lcm_log;
  app.add_option("--out", out, "HDF5 output (overrides config 'out')");
  app.add_option("--lcm-log", lcm_log, "also write an LCM event log (overrides config 'lcm_log')");
  return tool.Run(argc, argv, [&] {
    if (!out.empty()) options.overrides.push_back("out=" + out);
    if (!lcm_log.empty()) options.overrides.push_back("lcm_log=" + lcm_log);
    sgad::LoggerConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    sgad::Transport transport(config.lcm);
    sgad::LoggerNode node(config, transport, sgad::ConfigToYaml(config));
    spdlog::info("sgad-logger: recording {} at {}", config.out, transport.url());
    sgad::RunUntilSignal(node);
    spdlog::info("sgad-logger: {} episodes in {}; {} messages rejected, {} not recorded, {} written "
                 "with observations missing, {} requests for missing observations",
                 node.episodes_written(), config.out, node.rejected_messages(), node.errors(),
                 node.episodes_with_gaps(), node.fill_requests());
    return 0;
  });
}
