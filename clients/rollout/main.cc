// sgad-rollout: scripted rollout sweeps. Runs K seeded episodes per configuration
// (sampler x action horizon x drift speed) on M simulators against a policy service
// over LCM, and prints score and success with 95% intervals.
//   sgad-rollout --config configs/rollout/<x>.yaml [--set key=value ...] [--json]
//   sgad-rollout --checkpoint models/pusht_strong.h5 --sampler random --sampler selfgad:beta=40
//                --horizon 8 --drift 0 --episodes 50 --sims 2
//   sgad-rollout --config ... --slurm [--dry-run] [--slurm-wait SECONDS]   (a Slurm array job)
//   sgad-rollout --config ... --print-hashes   (each configuration's label and hash; runs nothing)

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "clients/rollout/rollout.h"
#include "clients/rollout/slurm.h"
#include "common/check/check.h"
#include "common/config/cli.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

/// "selfgad:beta=40:num_samples=4" -> "{name: selfgad, beta: 40, num_samples: 4}", one
/// entry of the config's `samplers` (its keys are checked when the config is loaded).
std::string SamplerSpec(const std::string& spec) {
  std::vector<std::string> fields;
  std::stringstream in(spec);
  std::string part;
  while (std::getline(in, part, ':')) {
    if (fields.empty()) {
      fields.push_back("name: " + part);
      continue;
    }
    const size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--sampler " + spec + ": expected name[:key=value...], got '" + part + "'");
    }
    fields.push_back(part.substr(0, eq) + ": " + part.substr(eq + 1));
  }
  if (fields.empty()) throw std::invalid_argument("--sampler: empty sampler");
  return fmt::format("{{{}}}", fmt::join(fields, ", "));
}

template <typename T>
std::string List(const std::vector<T>& v) {
  return fmt::format("[{}]", fmt::join(v, ", "));
}

}  // namespace

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-rollout", "sgad-rollout: seeded rollout sweeps of inference-time samplers over LCM", 1);
  CLI::App& app = tool.app();
  sgad::ConfigOptions& options = tool.options();
  std::string checkpoint, weak, task, out_dir;
  std::vector<std::string> samplers;
  std::vector<int> horizons;
  std::vector<double> drifts;
  int episodes = 0, sims = 0;
  bool json = false, quiet = false, slurm = false, dry_run = false, slurm_merge = false, print_hashes = false;
  int slurm_wait = 0;
  app.add_option("--checkpoint", checkpoint, "strong policy checkpoint (config 'checkpoint')");
  app.add_option("--weak-checkpoint", weak, "weak checkpoint for bid/contrast (config 'weak_checkpoint')");
  app.add_option("--task", task, "task name (config 'task')");
  app.add_option("--sampler", samplers,
                 "a sampler to compare, name[:key=value...], e.g. selfgad:beta=40:num_samples=4; "
                 "repeat for several (replaces config 'samplers')");
  app.add_option("--horizon", horizons, "action horizons h to compare (config 'action_horizons')");
  app.add_option("--drift", drifts, "drift speeds to compare, per step in x and y (config 'drift_speeds')");
  app.add_option("--episodes", episodes, "episodes per configuration (config 'episodes')");
  app.add_option("--sims", sims, "simulator processes (config 'sims')");
  app.add_option("--out-dir", out_dir, "results, logs and recordings (config 'out_dir')");
  app.add_flag("--json", json, "print one JSON line per configuration on stdout (the table goes to stderr)");
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--slurm", slurm,
               "submit the sweep to Slurm instead of running it: one array task per shard (a configuration "
               "x slurm.shard_episodes seeds), then a merge job (settings: slurm.*)");
  app.add_flag("--dry-run", dry_run, "with --slurm: print the batch scripts and the sbatch commands, submit nothing");
  app.add_option("--slurm-wait", slurm_wait,
                 "with --slurm: wait up to this many seconds for the jobs, then name any failed shard (exit 1)");
  app.add_flag("--slurm-merge", slurm_merge,
               "merge the shards of a Slurm sweep in out_dir into episodes.jsonl and results.jsonl (the merge job)");
  app.add_flag("--print-hashes", print_hashes,
               "print one JSON line per configuration, {\"run\": label, \"config\": hash}, the configuration "
               "hash its episodes carry in episodes.jsonl, and exit without running anything");
  return tool.Run(argc, argv, [&] {
    std::vector<std::string>& o = options.overrides;
    std::vector<std::string> cli;
    if (!checkpoint.empty()) cli.push_back("checkpoint=" + checkpoint);
    if (!weak.empty()) cli.push_back("weak_checkpoint=" + weak);
    if (!task.empty()) cli.push_back("task=" + task);
    if (!samplers.empty()) {
      std::vector<std::string> entries;
      for (const std::string& s : samplers) entries.push_back(SamplerSpec(s));
      cli.push_back("samplers=" + List(entries));
    }
    if (!horizons.empty()) cli.push_back("action_horizons=" + List(horizons));
    if (!drifts.empty()) cli.push_back("drift_speeds=" + List(drifts));
    if (episodes > 0) cli.push_back(fmt::format("episodes={}", episodes));
    if (sims > 0) cli.push_back(fmt::format("sims={}", sims));
    if (!out_dir.empty()) cli.push_back("out_dir=" + out_dir);
    o.insert(o.begin(), cli.begin(), cli.end());  // --set after them wins
    sgad::RolloutConfig config;
    if (sgad::LoadConfigOrPrint(options, &config)) return 0;
    SGAD_THROW_UNLESS(!dry_run || slurm, "--dry-run goes with --slurm");
    SGAD_THROW_UNLESS(slurm_wait == 0 || slurm, "--slurm-wait goes with --slurm");
    SGAD_THROW_UNLESS(slurm_wait >= 0, "--slurm-wait: seconds must be >= 0");
    SGAD_THROW_UNLESS(!(slurm && slurm_merge), "--slurm and --slurm-merge exclude each other");
    SGAD_THROW_UNLESS(!(print_hashes && (slurm || slurm_merge)), "--print-hashes excludes --slurm and --slurm-merge");
    if (print_hashes) {
      std::cout << sgad::PlannedHashesJson(sgad::PlanRuns(config)) << std::flush;
      return 0;
    }
    const auto print_runs = [&](const std::vector<sgad::RunSummary>& runs) {
      const std::string table = sgad::FormatTable(runs) + sgad::FormatPaired(sgad::PairedDifferences(runs));
      if (json) {
        std::cerr << table;
        for (const sgad::RunSummary& r : runs) std::cout << r.Json() << std::endl;
      } else {
        std::cout << table;
      }
    };
    if (slurm) {
      const sgad::RolloutConfig abs = sgad::AbsoluteConfig(config);
      const sgad::SlurmPlan plan = sgad::PlanSlurm(abs);
      const int skipped = static_cast<int>(plan.shards.size() - plan.todo.size());
      std::cerr << fmt::format("sgad-rollout: {} shards of {} episodes at most, {} to run, {} complete already\n",
                               plan.shards.size(), abs.slurm.shard_episodes, plan.todo.size(), skipped);
      if (dry_run) {
        if (!plan.todo.empty()) {
          std::cout << "# ---- " << plan.array_path << "  (sbatch --parsable " << plan.array_path << ")\n"
                    << plan.array_script;
        }
        std::vector<std::string> after = abs.slurm.merge_after;
        if (!plan.todo.empty()) after.insert(after.begin(), "<the array job>");
        std::cout << "# ---- " << plan.merge_path << "  (sbatch --parsable"
                  << (after.empty() ? std::string() : fmt::format(" --dependency=afterok:{}", fmt::join(after, ":")))
                  << " " << plan.merge_path << ")\n"
                  << plan.merge_script;
        return 0;
      }
      const sgad::SlurmSubmission sub = sgad::SubmitSlurm(abs, plan);
      std::cerr << fmt::format("sgad-rollout: submitted {}merge job {}; merged results in {}/results.jsonl\n",
                               sub.array_job.empty() ? std::string()
                                                     : fmt::format("array job {} ({} shards), ", sub.array_job,
                                                                   plan.todo.size()),
                               sub.merge_job, abs.out_dir);
      std::cout << fmt::format("{{\"slurm\":\"submitted\",\"array_job\":\"{}\",\"merge_job\":\"{}\","
                               "\"shards\":{},\"to_run\":{}}}",
                               sub.array_job, sub.merge_job, plan.shards.size(), plan.todo.size())
                << std::endl;
      if (slurm_wait > 0) {
        sgad::WaitSlurm(abs, sub, std::chrono::seconds(slurm_wait), std::chrono::milliseconds(1000));
        std::cerr << "sgad-rollout: every shard and the merge completed\n";
      }
      return 0;
    }
    if (slurm_merge) {
      const sgad::RolloutConfig abs = sgad::AbsoluteConfig(config);
      print_runs(sgad::MergeShards(abs));
      std::cerr << "merged: " << abs.out_dir << "/results.jsonl, " << abs.out_dir << "/episodes.jsonl\n";
      return 0;
    }
    const bool tty = isatty(fileno(stderr)) != 0;
    const auto progress = [&](const sgad::RunSpec& spec, const sgad::EpisodeOutcome& r, int done, int total) {
      if (quiet) return;
      const std::string line = fmt::format("{}: episode {}/{} (seed {}, {}, score {:.3f})", spec.Label(),
                                           done, total, r.seed, r.client_id, r.score);
      if (tty) {
        std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), done == total ? "\n" : "");
      } else if (done == total || done % 10 == 0) {
        std::fprintf(stderr, "%s\n", line.c_str());
      }
    };
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    const std::vector<sgad::RunSummary> runs = sgad::RunRollout(config, progress, &g_stop);
    print_runs(runs);
    for (const sgad::RunSummary& r : runs) {
      if (!r.record_path.empty()) std::cerr << "recorded " << r.spec.Label() << ": " << r.record_path << "\n";
    }
    std::cerr << "results: " << config.out_dir << "/results.jsonl, episodes: " << config.out_dir
              << "/episodes.jsonl\n";
    return 0;
  });
}
