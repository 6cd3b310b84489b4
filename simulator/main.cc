// sgad-sim: one simulator client. Runs a MuJoCo task and executes the action chunks the
// policy service answers, over LCM, until its episodes are done (or SHUTDOWN/SIGTERM).

#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "common/json/json.h"
#include "simulator/lcm/sim_node.h"
#include "simulator/registry.h"

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-sim", "sgad-sim: a simulator client executing policy action chunks over LCM", 2);
  CLI::App& app = tool.app();
  sgad::ConfigOptions& options = tool.options();
  std::string client, task;
  app.add_option("--client", client, "client id (overrides config 'client_id')");
  app.add_option("--task", task, fmt::format("task (overrides config 'task'): {}",
                                             fmt::join(sgad::TaskNames(), ", ")));
  return tool.Run(argc, argv, [&] {
    if (!client.empty()) options.overrides.push_back("client_id=" + client);
    if (!task.empty()) options.overrides.push_back("task=" + task);
    sgad::SimNodeConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    sgad::Transport transport(config.lcm);
    sgad::SimNode node(config, transport, sgad::ConfigToYaml(config));
    spdlog::info("sgad-sim {}: task '{}', {} clock, at {}", config.client_id, config.task,
                 config.clock, transport.url());
    for (const sgad::EpisodeOutcome& o : sgad::RunUntilSignal(node)) {
      std::cout << sgad::JsonLine(sgad::Json{{"client", config.client_id},
                                             {"episode", o.episode_id},
                                             {"seed", o.seed},
                                             {"steps", o.steps},
                                             {"score", o.score},
                                             {"success", o.success},
                                             {"held_steps", o.held_steps},
                                             {"late_chunks", o.late_chunks},
                                             {"delay_steps_mean", o.delay_steps_mean},
                                             {"delay_steps_max", o.delay_steps_max},
                                             {"diverged", o.diverged},
                                             {"chunks", o.chunks_accepted},
                                             {"bad_chunks", o.chunks_refused},
                                             {"rejected_messages", node.rejected_messages()}})
                << std::endl;
    }
    return 0;
  });
}
