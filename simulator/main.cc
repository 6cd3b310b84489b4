// sgad-sim: one simulator client. Runs a MuJoCo task and executes the action chunks the
// policy service answers, over LCM, until its episodes are done (or SHUTDOWN/SIGTERM).

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "common/json/json.h"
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
      std::cout << sgad::JsonLine(sgad::Json{{"client", config.client_id},
                                             {"episode", o.episode_id},
                                             {"seed", o.seed},
                                             {"steps", o.steps},
                                             {"score", o.score},
                                             {"success", o.success},
                                             {"held_steps", o.held_steps},
                                             {"late_chunks", o.late_chunks},
                                             {"chunks", o.chunks_accepted},
                                             {"bad_chunks", o.chunks_refused}})
                << std::endl;
    }
    g_node = nullptr;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sgad-sim: " << e.what() << "\n";
    return 2;
  }
}
