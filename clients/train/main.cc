// sgad-train: trains a diffusion policy on robomimic-format demonstrations.
//   sgad-train --dataset D.hdf5 --config configs/policy/<x>.yaml --out M.h5
//              [--set key=value ...] [--resume CKPT.h5] [--print-config] [--quiet]

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/config/cli.h"
#include "model/checkpoint.h"
#include "training/demo_loader.h"
#include "training/trainer.h"

namespace {

std::string FormatDuration(double seconds) {
  const auto s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

/// Draws a progress bar on a terminal (redrawn at most 4 times a second) or prints a
/// line every 5% of the run otherwise; validation results always get their own line.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}

  void operator()(const sgad::TrainProgress& p) {
    if (p.val_loss) last_val_ = *p.val_loss;
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool done = p.step == p.num_steps;
    const int64_t every = std::max<int64_t>(1, p.num_steps / 20);
    const bool due = tty_ ? now - last_draw_ > std::chrono::milliseconds(250)
                          : p.step % every == 0;
    if (!due && !done && !p.val_loss) return;
    last_draw_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * p.step / std::max<int64_t>(1, p.num_steps));
    const std::string line = fmt::format(
        "[{}{}] {}/{} loss {:.4f}{} lr {:.2e} | {:.1f} steps/s | ETA {}", std::string(filled, '#'),
        std::string(kWidth - filled, '.'), p.step, p.num_steps, p.loss,
        last_val_ >= 0 ? fmt::format(" val {:.4f}", last_val_) : std::string(), p.lr, p.steps_per_s,
        FormatDuration(p.eta_s));
    if (tty_) {
      std::fprintf(stderr, "\r%s\033[K", line.c_str());
      if (done || p.val_loss || p.checkpointed) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "%s%s\n", line.c_str(), p.checkpointed ? " (checkpoint)" : "");
    }
  }

 private:
  bool quiet_, tty_;
  double last_val_ = -1;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-train", "sgad-train: trains a diffusion policy on robomimic HDF5 demonstrations", 1);
  CLI::App& app = tool.app();
  const sgad::ConfigOptions& config_options = tool.options();
  std::string dataset, out, resume, inference_out;
  bool quiet = false;
  int64_t stop_at = 0;
  app.add_option("--dataset", dataset, "robomimic-format HDF5 demonstrations")->check(CLI::ExistingFile);
  app.add_option("--out", out, "checkpoint to write (every train.checkpoint_every steps and at the end)");
  app.add_option("--resume", resume, "continue from this training checkpoint")->check(CLI::ExistingFile);
  app.add_option("--inference-out", inference_out,
                 "also write the final weights without the optimizer state (a third of the size; "
                 "serves and loads like --out, but cannot be resumed)");
  app.add_option("--stop-at", stop_at,
                 "stop after this optimizer step (the schedule still spans train.num_steps; "
                 "--resume continues the same run), e.g. for an early weak model")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", quiet, "no progress output");
  return tool.Run(argc, argv, [&] {
    sgad::TrainingRunConfig config;
    if (sgad::LoadConfigOrPrint(config_options, &config)) return 0;
    if (dataset.empty() || out.empty()) {
      std::cerr << "sgad-train: --dataset and --out are required (see --help)\n";
      return 2;
    }
    const sgad::EpisodeDataset data = sgad::LoadRobomimicEpisodes(dataset, config.policy.obs_keys);
    sgad::Trainer trainer(config, data);
    if (!resume.empty()) trainer.Resume(sgad::LoadCheckpoint(resume));
    if (!quiet) {
      std::fprintf(stderr, "sgad-train: %zu episodes, %lld training / %lld validation windows, "
                           "%lld parameters, scheduler %s, from step %lld\n",
                   data.episodes.size(), static_cast<long long>(trainer.num_train_windows()),
                   static_cast<long long>(trainer.num_val_windows()),
                   static_cast<long long>(trainer.learner().network().layout().size()),
                   trainer.config().policy.scheduler.type.c_str(),
                   static_cast<long long>(trainer.step()));
    }
    ProgressPrinter printer(quiet);
    trainer.Run(out, [&printer](const sgad::TrainProgress& p) { printer(p); }, stop_at);
    if (!quiet) std::fprintf(stderr, "sgad-train: wrote %s\n", out.c_str());
    if (!inference_out.empty()) {
      sgad::Checkpoint inference = sgad::LoadCheckpoint(out);
      inference.train_state.reset();
      sgad::SaveCheckpoint(inference_out, inference);
      if (!quiet) std::fprintf(stderr, "sgad-train: wrote %s (inference only)\n", inference_out.c_str());
    }
    return 0;
  });
}
