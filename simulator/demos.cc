#include "simulator/demos.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "common/robomimic/robomimic.h"
#include "common/stats/stats.h"
#include "simulator/perturbation.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Appends `v` as row `row` of `m` (which has enough rows and v.size() columns).
void SetRow(RowMatrix& m, Eigen::Index row, const Eigen::VectorXd& v) { m.row(row) = v.transpose(); }

/// Records one expert episode into `episode`; returns whether it succeeded. The task
/// executes noise.Apply(expert action), with draws from `noise_seed`; the recorded action
/// stays the expert's.
bool RollOut(Task& task, Expert& expert, uint64_t task_seed, uint64_t expert_seed,
             ActionNoise& noise, uint64_t noise_seed, RobomimicEpisode& episode) {
  task.Reset(task_seed);
  expert.Reset(expert_seed);
  noise.Reset();
  std::mt19937_64 noise_rng(noise_seed);
  const int horizon = task.Horizon();
  const std::vector<ObsKey> keys = task.ObservationKeys();
  RowMatrix actions(horizon, task.ActionSize());
  RowMatrix states(horizon, task.State().size());
  RowMatrix obs(horizon, task.ObservationSize()), next_obs(horizon, task.ObservationSize());
  Eigen::VectorXd rewards(horizon);
  bool success = false;
  int n = 0;
  while (!task.Done()) {
    const Eigen::VectorXd action = expert.Act();
    SetRow(obs, n, task.Observation());
    SetRow(states, n, task.State());
    const StepResult r = task.Step(noise.Apply(action, noise_rng));
    SetRow(actions, n, action.cwiseMax(task.ActionLow()).cwiseMin(task.ActionHigh()));
    SetRow(next_obs, n, task.Observation());
    rewards[n] = r.reward;
    success = success || r.success;
    ++n;
  }
  episode = RobomimicEpisode();
  episode.actions = actions.topRows(n);
  episode.states = states.topRows(n);
  episode.rewards = rewards.head(n);
  episode.dones.assign(n, 0);
  episode.dones.back() = 1;
  Eigen::Index offset = 0;
  for (const ObsKey& k : keys) {
    episode.obs[k.name] = obs.block(0, offset, n, k.size);
    episode.next_obs[k.name] = next_obs.block(0, offset, n, k.size);
    offset += k.size;
  }
  episode.attributes["mode"] = expert.Mode();
  episode.attributes["seed"] = static_cast<uint64_t>(task_seed);
  return success;
}

/// The p1..pN fields of DemosSummary::Json() (each with a leading ", "); "" when the
/// task has no stages.
}  // namespace

uint64_t DeriveSeed(uint64_t base, uint64_t index, uint64_t stream) {
  return SplitMix64(SplitMix64(SplitMix64(base) ^ index) ^ (stream * 0xd1b54a32d192ed03ULL));
}

std::string DemosSummary::Json() const {
  const RateInterval ci = WilsonCi95(succeeded, attempted);
  sgad::Json modes_json = sgad::Json::object();
  int min_count = succeeded > 0 ? std::numeric_limits<int>::max() : 0;
  for (const auto& [mode, count] : modes) {
    modes_json[mode] = count;
    min_count = std::min(min_count, count);
  }
  const double min_share = (succeeded > 0 && modes.size() >= 2) ? double(min_count) / succeeded : 0.0;
  sgad::Json line{{"task", task},
                  {"attempted", attempted},
                  {"succeeded", succeeded},
                  {"success_rate", SuccessRate()},
                  {"success_ci95", {ci.low, ci.high}},
                  {"mean_score", mean_score},
                  {"mean_length", mean_length},
                  {"modes", modes_json},
                  {"min_mode_share", min_share}};
  // Staged tasks: p_k, the share of attempted episodes completing at least k stages.
  for (size_t k = 0; k < stages_at_least.size(); ++k) {
    line["p" + std::to_string(k + 1)] =
        attempted > 0 ? double(stages_at_least[k]) / attempted : 0.0;
  }
  return JsonLine(line);
}

DemosSummary GenerateDemos(const DemosConfig& config, const DemosProgress& progress) {
  ValidateConfig(config);
  std::unique_ptr<Task> task = MakeTask(config.task, config.task_config);
  std::unique_ptr<Expert> expert = MakeExpert(*task, config.expert);
  ActionNoise noise(config.action_noise, task->ActionLow(), task->ActionHigh());
  std::unique_ptr<RobomimicWriter> writer;
  if (!config.out.empty()) {
    writer = std::make_unique<RobomimicWriter>(config.out, task->EnvArgsJson());
    writer->SetDataAttribute("generator", std::string("sgad-demos"));
    if (expert->UsesVariance()) writer->SetDataAttribute("expert_variance", config.expert.variance);
    if (config.action_noise.type != "none") {
      writer->SetDataAttribute("action_noise", config.action_noise.type);
      writer->SetDataAttribute("action_noise_sigma", config.action_noise.sigma);
      if (config.action_noise.type == "correlated") {
        writer->SetDataAttribute("action_noise_correlation", config.action_noise.correlation);
      }
    }
  }
  DemosSummary summary;
  summary.task = config.task;
  double score_sum = 0.0, length_sum = 0.0;
  const uint64_t base = static_cast<uint64_t>(config.seed);
  for (int i = 0; i < config.episodes; ++i) {
    RobomimicEpisode episode;
    const bool ok = RollOut(*task, *expert, DeriveSeed(base, i, 0), DeriveSeed(base, i, 1), noise,
                            DeriveSeed(base, i, 3), episode);
    ++summary.attempted;
    score_sum += task->Score();
    summary.stages_at_least.resize(task->NumStages(), 0);
    for (int k = 0; k < task->NumStages(); ++k) summary.stages_at_least[k] += task->StagesCompleted() > k;
    if (ok) {
      ++summary.succeeded;
      ++summary.modes[expert->Mode()];
      length_sum += static_cast<double>(episode.NumSamples());
      if (writer) writer->Append(episode);
    }
    if (progress) progress(i + 1, summary.succeeded, config.episodes);
  }
  summary.mean_score = score_sum / summary.attempted;
  summary.mean_length = summary.succeeded > 0 ? length_sum / summary.succeeded : 0.0;
  if (writer) {
    std::mt19937_64 split_rng(DeriveSeed(base, 0, 2));
    for (const auto& [name, demos] : TrainValidSplit(writer->DemoNames(), config.valid_fraction, split_rng)) {
      writer->WriteMask(name, demos);
    }
    writer->Close();
  }
  return summary;
}

}  // namespace sgad
