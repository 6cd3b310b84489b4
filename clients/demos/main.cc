// sgad-demos: generates scripted-expert demonstrations as a robomimic HDF5 dataset.
// Keeps only successful episodes; prints a progress bar on stderr and, as its last
// stdout line, a JSON summary {"task", "attempted", "succeeded", "success_rate", ...}.

#include <cstdio>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/config/cli.h"
#include "simulator/demos.h"
#include "simulator/registry.h"

namespace {

void DrawProgress(int done, int succeeded, int total) {
  constexpr int kWidth = 40;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r[%s] %d/%d episodes, %d kept", bar.c_str(), done, total, succeeded);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-demos", "Generate scripted-expert demonstrations as a robomimic HDF5 dataset.", 1);
  CLI::App& app = tool.app();
  const sgad::ConfigOptions& config_options = tool.options();
  std::string task, variance, out, drift_target, task_config, control;
  int episodes = 0;
  int64_t seed = 0;
  double drift = 0.0, action_noise = 0.0;
  bool quiet = false;
  app.add_option("--task", task, "task name (" + [] {
    std::string s;
    for (const std::string& n : sgad::TaskNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }() + ")");
  app.add_option("--episodes", episodes, "episodes to attempt")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "base seed");
  app.add_option("--variance", variance, "expert variance level")
      ->check(CLI::IsMember({"low", "medium", "high"}));
  app.add_option("--drift", drift, "drift speed v: the target moves (v, v) per control step");
  app.add_option("--drift-target", drift_target,
                 "drift target (default: the task's first, e.g. goal for push_t)");
  app.add_option("--control", control,
                 "what an action commands: delta or position (default: the task's first; "
                 "push_t and block_push take position only, the gripper tasks both)");
  app.add_option("--task-config", task_config, "task YAML (configs/tasks/*.yaml: drift, horizon, control)")
      ->check(CLI::ExistingFile);
  app.add_option("--action-noise", action_noise,
                 "noise on the executed actions, std as a fraction of each action's half-range "
                 "(the dataset keeps the expert's action; default 0: none). Gaussian, unless "
                 "the config's action_noise.type is correlated")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--out", out, "output HDF5 path (omit to only measure)");
  app.add_flag("--quiet", quiet, "no progress bar");
  return tool.Run(argc, argv, [&] {
    sgad::DemosConfig config = sgad::LoadConfig<sgad::DemosConfig>(config_options);
    if (!task.empty()) config.task = task;
    if (episodes > 0) config.episodes = episodes;
    if (app.count("--seed")) config.seed = seed;
    if (!variance.empty()) config.expert.variance = variance;
    if (!out.empty()) config.out = out;
    if (app.count("--action-noise")) {
      // Sets sigma; a config's correlated noise stays correlated.
      if (config.action_noise.type == "none") config.action_noise.type = "gaussian";
      config.action_noise.sigma = action_noise;
    }
    if (!task_config.empty()) config.task_config = sgad::LoadConfig<sgad::TaskConfig>(task_config);
    if (app.count("--drift")) {
      if (drift_target.empty()) {
        const std::vector<std::string> targets = sgad::MakeTask(config.task)->DriftTargets();
        if (targets.empty()) throw std::invalid_argument("task '" + config.task + "' has no drift targets");
        drift_target = targets.front();
      }
      config.task_config.drift.velocity_x = drift;
      config.task_config.drift.velocity_y = drift;
    }
    if (!drift_target.empty()) config.task_config.drift.target = drift_target;
    if (!control.empty()) config.task_config.control = control;
    if (config_options.print) {
      std::cout << sgad::ConfigToYaml(config);
      return 0;
    }
    const sgad::DemosSummary summary =
        sgad::GenerateDemos(config, quiet ? sgad::DemosProgress() : sgad::DemosProgress(DrawProgress));
    std::cout << summary.Json() << std::endl;
    return 0;
  });
}
