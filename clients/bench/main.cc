// sgad-bench: benchmarks, measured side by side in one run.
//   sgad-bench sampler [--json] [--checkpoint M.h5] [--weak W.h5] [--scheduler S] [--reps N] [--threads T...]
//   sgad-bench policy  [--json] [--reps N] [--checkpoint M.h5] [--scheduler S]... [--batch B]...
//                      [--threads T] [--skip-training]   FMA peak, sampling latency, training speed
//   sgad-bench sim     [--json] [--steps N]    simulation throughput of every task
//   sgad-bench lcm     [--json] [--url U] [--clients 1 8 64]   observation->chunk over LCM, overhead per request
//   sgad-bench auth    [--json] [--sizes B...] [--messages N]   cost of authenticated messages
//   sgad-bench soak    [--json] [--clients 64] [--minutes 10]   memory and latency over minutes

#include <iostream>

#include <CLI/CLI.hpp>

#include <fmt/format.h>

#include "clients/bench/auth_bench.h"
#include "clients/bench/lcm_bench.h"
#include "clients/bench/soak_bench.h"
#include "clients/bench/sampler_bench.h"
#include "common/config/cli.h"
#include "training/learner.h"
#include "clients/bench/policy_bench.h"
#include "simulator/benchmark.h"
#include "simulator/registry.h"

int main(int argc, char** argv) {
  sgad::LogToStderr();
  CLI::App app("sgad-bench: benchmarks of selfgad, measured side by side in one run");
  app.require_subcommand(1);

  sgad::SamplerBenchOptions sampler_options;
  bool json = false;
  CLI::App* sampler = app.add_subcommand(
      "sampler", "in-process cost of one decision of each registered sampler");
  sampler->add_flag("--json", json, "one JSON line per configuration");
  sampler->add_option("--checkpoint", sampler_options.checkpoint,
                      "strong policy checkpoint (default: an untrained PushT-sized policy)")
      ->check(CLI::ExistingFile);
  sampler->add_option("--weak", sampler_options.weak_checkpoint, "weak policy checkpoint, for samplers that need one")
      ->check(CLI::ExistingFile);
  sampler->add_option("--scheduler", sampler_options.scheduler,
                      "sample with this scheduler instead of the policy's (ddpm, ddim, ...)")
      ->check(CLI::IsMember({"ddpm", "ddim", "edm", "flow"}));
  sampler->add_option("--reps", sampler_options.repetitions, "timed decisions per configuration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sampler->add_option("--seed", sampler_options.seed, "seed of the decisions")->capture_default_str();
  sampler->add_option("--threads", sampler_options.threads,
                      "thread budgets to measure each sampler at, interleaved (e.g. 1 2)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  int policy_reps = 20;
  std::string policy_checkpoint;
  std::vector<std::string> policy_schedulers;
  std::vector<int> policy_batches{1, 16};
  int policy_threads = 1;
  bool skip_training = false;
  CLI::App* policy = app.add_subcommand(
      "policy", "one core's FMA peak, sampling latency of each scheduler at batch 1 and 16 "
                "(GFLOP/s and fraction of the peak), and training throughput");
  policy->add_flag("--json", json, "one JSON line per measurement");
  policy->add_option("--reps", policy_reps, "timed calls per measurement")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  policy->add_option("--checkpoint", policy_checkpoint,
                     "sample, and train, this checkpoint's network (default: an untrained "
                     "PushT-sized policy, the same network cost)")
      ->check(CLI::ExistingFile);
  policy->add_option("--scheduler", policy_schedulers,
                     "schedulers to measure (default: ddpm ddim edm flow; ddpm ddim for a "
                     "DDPM-trained checkpoint)")
      ->check(CLI::IsMember({"ddpm", "ddim", "edm", "flow"}));
  policy->add_option("--batch", policy_batches, "batch sizes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  policy->add_option("--threads", policy_threads, "OpenMP threads for sampling")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  policy->add_flag("--skip-training", skip_training, "do not measure training throughput");

  int64_t sim_steps = 3000;
  CLI::App* sim = app.add_subcommand("sim", "control steps per second of every simulated task");
  sim->add_flag("--json", json, "one JSON line per task");
  sim->add_option("--steps", sim_steps, "control steps per task")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  sgad::LcmBenchOptions lcm_options;
  bool no_isolate = false;
  CLI::App* lcm = app.add_subcommand(
      "lcm", "observation published -> chunk received over LCM for 1, 8 and 64 lockstep clients "
             "asking in rounds, with each request's overhead (end-to-end minus the service's compute "
             "time the chunk reports); a lost or late chunk fails the command (udpm runs in a "
             "private network namespace this command creates: run as root)");
  lcm->add_flag("--json", json, "one JSON line per client count");
  lcm->add_option("--url", lcm_options.url, "LCM URL")->capture_default_str();
  lcm->add_flag("--no-isolate", no_isolate,
                "do not create a private network namespace (run it inside one you made)");
  lcm->add_option("--clients", lcm_options.clients, "client counts")->capture_default_str();
  lcm->add_option("--decisions", lcm_options.decisions, "timed decisions per client")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  lcm->add_option("--checkpoint", lcm_options.checkpoint,
                  "policy checkpoint (default: an untrained PushT-sized policy)")
      ->check(CLI::ExistingFile);
  lcm->add_option("--scheduler", lcm_options.scheduler, "sampling scheduler (empty: the policy's own)")
      ->capture_default_str();
  lcm->add_option("--publish-lanes", lcm_options.publish_lanes,
                  "the service's lcm.publish_lanes, each measured in turn")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  lcm->add_option("--receive", lcm_options.receive,
                  "lcm.receive of the service and the clients (lcm: LCM's receive thread; direct: "
                  "the handling thread reads the socket), each measured in turn")
      ->check(CLI::IsMember({"lcm", "direct"}))
      ->capture_default_str();
  lcm->add_option("--send", lcm_options.send,
                  "lcm.send of the service and the clients (lcm: LCM's sendmsg per message; direct: "
                  "a batch's chunks in one sendmmsg; one publish lane only), each measured in turn "
                  "with every receive mode")
      ->check(CLI::IsMember({"lcm", "direct"}))
      ->capture_default_str();
  lcm->add_option("--samples", lcm_options.samples_path,
                  "append every timed request to this file, one JSON line each (to look at the tail)");
  lcm->add_option("--chunk-url", lcm_options.chunk_url,
                  "the service sends chunks here and the clients listen here (lcm.publish_url; "
                  "udpm:// on another port); empty: --url both ways");
  lcm->add_option("--max-batch", lcm_options.max_batch, "the service's server.max_batch")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  lcm->add_option("--warmup", lcm_options.warmup, "untimed rounds per client count")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  lcm->add_option("--chunk-timeout-ms", lcm_options.chunk_timeout_ms,
                  "a chunk not received this long after its observation counts as lost (fails), ms")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  lcm->add_option("--test-drop-every", lcm_options.drop_every,
                  "test hook: ignore every k-th chunk received, as if lost (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  sgad::AuthBenchOptions auth_options;
  CLI::App* auth = app.add_subcommand(
      "auth", "cost per message of authentication (seal: trailer and MAC; open: MAC, clock and replay "
              "window), and through a memq transport with and without a key");
  auth->add_flag("--json", json, "one JSON line per message size");
  auth->add_option("--sizes", auth_options.sizes, "payload sizes, bytes")->capture_default_str();
  auth->add_option("--messages", auth_options.messages, "timed messages per size")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  sgad::SoakOptions soak_options;
  bool soak_no_isolate = false, soak_no_auth = false;
  CLI::App* soak = app.add_subcommand(
      "soak", "lockstep clients against one policy service for minutes: RSS every second, chunks/s and "
              "latency per window, and whether memory stays flat (udpm in a private network namespace "
              "this command creates: run as root)");
  soak->add_flag("--json", json, "one JSON line per window and a verdict line");
  soak->add_option("--url", soak_options.url, "LCM URL")->capture_default_str();
  soak->add_flag("--no-isolate", soak_no_isolate,
                 "do not create a private network namespace (run it inside one you made)");
  soak->add_option("--clients", soak_options.clients, "lockstep clients")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  soak->add_option("--minutes", soak_options.minutes, "run time, minutes")->capture_default_str();
  soak->add_option("--window-s", soak_options.window_s, "reporting window, seconds")->capture_default_str();
  soak->add_option("--episode-steps", soak_options.episode_steps, "control steps per client episode")
      ->capture_default_str();
  soak->add_flag("--no-auth", soak_no_auth, "run without a deployment key");
  soak->add_option("--checkpoint", soak_options.checkpoint,
                   "policy checkpoint (default: an untrained PushT-sized policy)")
      ->check(CLI::ExistingFile);
  soak->add_option("--scheduler", soak_options.scheduler, "sampling scheduler (empty: the policy's own)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    if (auth->parsed()) sgad::PrintAuthBench(sgad::RunAuthBench(auth_options), json, std::cout);
    if (soak->parsed()) {
      soak_options.authenticate = !soak_no_auth;
      if (!soak_no_isolate && soak_options.url.rfind("udpm://", 0) == 0) sgad::EnterPrivateNetwork();
      const sgad::SoakResult r = sgad::RunSoak(soak_options, json, std::cout);
      sgad::PrintSoakVerdict(r, soak_options, json, std::cout);
    }
    if (lcm->parsed()) {
      lcm_options.isolate = !no_isolate;
      if (lcm_options.isolate && lcm_options.url.rfind("udpm://", 0) == 0) sgad::EnterPrivateNetwork();
      const sgad::SyscallCost cost = sgad::MeasureSyscallCost();
      sgad::PrintLcmBench(cost, sgad::RunLcmBench(lcm_options), lcm_options.url, json, std::cout);
    }
    if (sampler->parsed()) {
      sgad::PrintSamplerBench(sgad::RunSamplerBench(sampler_options), json, std::cout);
    }
    if (policy->parsed()) {
      const sgad::PeakBench peak = sgad::BenchmarkFmaPeak();
      std::cout << (json ? peak.ToJson()
                         : fmt::format("FMA peak ({}, {} accumulators x {} lanes): {:.1f} GFLOP/s per core",
                                       peak.isa, peak.accumulators, peak.lanes, peak.gflops))
                << "\n";
      const auto measure = [&](const sgad::Policy& p) {
        for (int batch : policy_batches) {
          const sgad::SamplingBench b =
              sgad::BenchmarkSampling(p, batch, policy_reps, 1, policy_threads, peak.gflops);
          std::cout << (json ? b.ToJson()
                             : fmt::format("{:<5} steps {:>3} batch {:>3}: median {:>10.1f} us, p99 {:>10.1f} us, "
                                           "{:.1f} GFLOP/s ({:.0f}% of {} thread(s) at peak)",
                                           b.scheduler, b.steps, b.batch, b.median_us, b.p99_us, b.gflops,
                                           100 * b.peak_fraction, b.threads))
                    << "\n";
        }
      };
      // Training is measured on the checkpoint's network and sizes, else on the
      // PushT-sized default.
      sgad::PolicyConfig train_config;
      train_config.obs_dim = 20;
      train_config.action_dim = 2;
      if (!policy_checkpoint.empty()) {
        sgad::Policy p = sgad::Policy::Load(policy_checkpoint);
        train_config = p.config();
        const std::vector<std::string> schedulers =
            policy_schedulers.empty() ? std::vector<std::string>{"ddpm", "ddim"} : policy_schedulers;
        for (const std::string& scheduler : schedulers) {
          sgad::SchedulerConfig sc = p.config().scheduler;
          sc.type = scheduler;
          p.SetScheduler(sc);
          measure(p);
        }
      } else {
        const std::vector<std::string> schedulers =
            policy_schedulers.empty() ? std::vector<std::string>{"ddpm", "ddim", "edm", "flow"}
                                      : policy_schedulers;
        // The PushT-sized model of configs/policy/pusht_*.yaml (O=20, A=2, H=16, To=2).
        for (const std::string& scheduler : schedulers) {
          sgad::PolicyConfig c;
          c.obs_dim = 20;
          c.action_dim = 2;
          c.scheduler.type = scheduler;
          const sgad::Policy p(c, sgad::Normalizer(Eigen::VectorXd::Zero(20), Eigen::VectorXd::Constant(20, 512)),
                               sgad::Normalizer(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, 512)),
                               sgad::MakeDenoiser<float>(c.network, sgad::ShapeOf(c), 1));
          measure(p);
        }
      }
      if (!skip_training) {
        const sgad::TrainingBench t =
            sgad::BenchmarkTraining(train_config, sgad::TrainConfig{}, policy_reps);
        std::cout << (json ? t.ToJson()
                           : fmt::format("training batch {}: {:.1f} steps/s, {:.0f} samples/s, {:.1f} GFLOP/s",
                                         t.batch, t.steps_per_s, t.train_samples_per_s, t.gflops))
                  << "\n";
      }
    }
    if (sim->parsed()) {
      for (const std::string& task : sgad::TaskNames()) {
        const sgad::SimBenchmarkResult r = sgad::BenchmarkTask(task, sim_steps, 1);
        std::cout << (json ? r.Json()
                           : fmt::format("{:<12} {:>10.0f} control steps/s, {:>8.1f}x realtime", r.task,
                                         r.steps_per_s, r.realtime_factor))
                  << "\n";
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sgad-bench: " << e.what() << "\n";
    return 2;
  }
}
