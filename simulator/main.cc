// sgad-sim: one simulator client. Runs a MuJoCo task and executes the action chunks the
// policy service answers, over LCM, until its episodes are done (or SHUTDOWN/SIGTERM).

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "simulator/lcm/sim_node.h"
#include "simulator/registry.h"

namespace {
sgad::SimNode* g_node = nullptr;  // non-owning, for the signal handler
void OnSignal(int) {
  if (g_node) g_node->Stop();
}
}  // namespace

int main(int argc, char** argv) {
  sgad::LogToStderr();
  CLI::App app("sgad-sim: a simulator client executing policy action chunks over LCM");
  sgad::ConfigOptions options;
  sgad::AddConfigOptions(app, &options);
  std::string client, task;
  app.add_option("--client", client, "client id (overrides config 'client_id')");
  app.add_option("--task", task, fmt::format("task (overrides config 'task'): {}",
                                             fmt::join(sgad::TaskNames(), ", ")));
  CLI11_PARSE(app, argc, argv);
  try {
    if (!client.empty()) options.overrides.push_back("client_id=" + client);
    if (!task.empty()) options.overrides.push_back("task=" + task);
    sgad::SimNodeConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    sgad::Transport transport(config.lcm);
    sgad::SimNode node(config, transport, sgad::ConfigToYaml(config));
    g_node = &node;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    spdlog::info("sgad-sim {}: task '{}', {} clock, at {}", config.client_id, config.task,
                 config.clock, transport.url());
    for (const sgad::EpisodeOutcome& o : node.Run()) {
      std::cout << fmt::format(
                       "{{\"client\":\"{}\",\"episode\":{},\"seed\":{},\"steps\":{},\"score\":{:.4f},"
                       "\"success\":{},\"held_steps\":{},\"late_chunks\":{},\"chunks\":{},\"bad_chunks\":{}}}",
                       config.client_id, o.episode_id, o.seed, o.steps, o.score,
                       o.success ? "true" : "false", o.held_steps, o.late_chunks, o.chunks_accepted,
                       o.chunks_refused)
                << std::endl;
    }
    g_node = nullptr;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sgad-sim: " << e.what() << "\n";
    return 2;
  }
}
