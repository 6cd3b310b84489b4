// sgad-policy: the policy service. Loads a checkpoint and serves action chunks to every
// simulator client on LCM until SIGINT or SIGTERM.

#include <memory>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/config/cli.h"
#include "service/lcm/policy_node.h"
#include "service/samplers/registry.h"

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-policy", "sgad-policy: serves diffusion-policy action chunks over LCM", 2);
  CLI::App& app = tool.app();
  sgad::ConfigOptions& options = tool.options();
  std::string checkpoint;
  app.add_option("--checkpoint", checkpoint, "policy checkpoint (overrides config 'checkpoint')")
      ->check(CLI::ExistingFile);
  app.footer("Samplers (server.sampler.name; their settings are keys beside it, e.g.\n"
             "--set server.sampler.name=selfgad --set server.sampler.beta=40):\n" +
             sgad::SamplerHelp());
  return tool.Run(argc, argv, [&] {
    if (!checkpoint.empty()) options.overrides.push_back("checkpoint=" + checkpoint);
    sgad::PolicyNodeConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    if (config.checkpoint.empty()) throw sgad::ConfigError("checkpoint: no policy checkpoint given (--checkpoint or config 'checkpoint')");
    const sgad::Policy strong = sgad::Policy::Load(config.checkpoint);
    std::unique_ptr<sgad::Policy> weak;
    if (!config.weak_checkpoint.empty()) {
      weak = std::make_unique<sgad::Policy>(sgad::Policy::Load(config.weak_checkpoint));
    }
    sgad::Transport transport(config.lcm);
    sgad::PolicyNode node(config, transport, strong, weak.get(), sgad::ConfigToYaml(config));
    spdlog::info("sgad-policy: serving '{}' with sampler '{}' at {}", config.checkpoint,
                 config.server.sampler.name, transport.url());
    sgad::RunUntilSignal(node);
    spdlog::info("sgad-policy: stopped after {} chunks", node.stats().chunks_served);
    return 0;
  });
}
