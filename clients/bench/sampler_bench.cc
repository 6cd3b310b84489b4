#include "clients/bench/sampler_bench.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <ostream>
#include <stdexcept>

#include <omp.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/json/json.h"

#include "training/learner.h"
#include "model/policy.h"
#include "common/stats/stats.h"
#include "service/samplers/registry.h"
#include "service/samplers/sampler.h"

namespace sgad {

Policy UntrainedPushTPolicy(uint64_t seed) {
  PolicyConfig c;
  c.obs_dim = 20;
  c.action_dim = 2;
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(20), hi = Eigen::VectorXd::Constant(20, 512);
  Normalizer obs(lo, hi);
  Normalizer act(Eigen::Vector2d(0, 0), Eigen::Vector2d(512, 512));
  return Policy(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), seed));
}

Policy BenchPolicy(const std::string& path, uint64_t seed, const std::string& scheduler) {
  Policy p = path.empty() ? UntrainedPushTPolicy(seed) : Policy::Load(path);
  if (!scheduler.empty() && scheduler != p.config().scheduler.type) {
    SchedulerConfig s = p.config().scheduler;
    s.type = scheduler;
    p.SetScheduler(s);
  }
  return p;
}

std::string SamplerBenchRow::ToJson() const {
  return JsonLine(Json{{"bench", "sampler"},
                       {"method", method},
                       {"samples", samples},
                       {"scheduler", scheduler},
                       {"steps", steps},
                       {"threads", threads},
                       {"median_us", RoundTo(median_us, 1)},
                       {"p99_us", RoundTo(p99_us, 1)}});
}

std::vector<SamplerBenchRow> RunSamplerBench(const SamplerBenchOptions& options) {
  if (options.repetitions < 1) throw std::invalid_argument("repetitions must be >= 1");
  if (options.threads.empty()) throw std::invalid_argument("threads: give at least one count");
  for (int t : options.threads) {
    if (t < 1) throw std::invalid_argument("threads must be >= 1, got " + std::to_string(t));
  }
  const Policy strong = BenchPolicy(options.checkpoint, options.seed, options.scheduler);
  const Policy weak = BenchPolicy(options.weak_checkpoint, options.seed + 1, options.scheduler);
  const PolicyConfig& pc = strong.config();

  struct Case {
    std::string name;
    int samples;
    int threads;
  };
  // Every registered sampler at each of its benchmark sample counts, in registry order,
  // at each thread budget.
  std::vector<Case> cases;
  for (const SamplerInfo& info : SamplerRegistry()) {
    for (int n : info.bench_samples) {
      for (int t : options.threads) cases.push_back({info.name, n, t});
    }
  }
  std::vector<std::unique_ptr<Sampler>> samplers;
  for (const Case& c : cases) {
    samplers.push_back(std::make_unique<Sampler>(SamplerConfig(c.name, c.samples), strong, &weak));
  }

  // A client mid-episode: its prior is a chunk the policy itself produced.
  Eigen::MatrixXd obs = Eigen::MatrixXd::Constant(pc.obs_dim, pc.obs_horizon, 0.0);
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = 200.0 + 3.0 * static_cast<double>(i);
  ClientState state;
  const Sampler first(SamplerConfig{}, strong);
  const SamplerResult prior = first.Decide({SamplerRequest{obs, nullptr, options.seed}}).at(0);
  state.Accept(prior.chunk, pc.action_horizon, prior.trajectory);

  std::vector<std::vector<double>> times(cases.size());
  const int rounds = options.warmup + options.repetitions;
  for (int round = 0; round < rounds; ++round) {
    for (size_t i = 0; i < cases.size(); ++i) {
      const int budget = omp_get_max_threads();
      omp_set_num_threads(cases[i].threads);
      const auto t0 = std::chrono::steady_clock::now();
      samplers[i]->Decide({SamplerRequest{obs, &state, options.seed + static_cast<uint64_t>(round)}});
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      omp_set_num_threads(budget);
      if (round >= options.warmup) times[i].push_back(us);
    }
  }

  std::vector<SamplerBenchRow> rows;
  for (size_t i = 0; i < cases.size(); ++i) {
    SamplerBenchRow r;
    r.method = cases[i].name;
    r.samples = cases[i].samples;
    r.scheduler = strong.scheduler().name();
    r.steps = strong.scheduler().num_steps();
    r.threads = cases[i].threads;
    r.median_us = Quantile(times[i], 0.5);
    r.p99_us = Quantile(times[i], 0.99);
    rows.push_back(r);
  }
  return rows;
}

void PrintSamplerBench(const std::vector<SamplerBenchRow>& rows, bool json, std::ostream& out) {
  const int first_threads = rows.empty() ? 1 : rows.front().threads;
  auto find = [&](const std::string& method, int samples,
                  int threads = -1) -> const SamplerBenchRow* {
    if (threads < 0) threads = first_threads;
    for (const SamplerBenchRow& r : rows) {
      if (r.method == method && r.samples == samples && r.threads == threads) return &r;
    }
    return nullptr;
  };
  if (!json) {
    out << fmt::format("{:<10} {:>7} {:>9} {:>6} {:>7} {:>12} {:>12}\n", "method", "samples",
                       "scheduler", "steps", "threads", "median_us", "p99_us");
  }
  for (const SamplerBenchRow& r : rows) {
    out << (json ? r.ToJson()
                 : fmt::format("{:<10} {:>7} {:>9} {:>6} {:>7} {:>12.1f} {:>12.1f}", r.method,
                               r.samples, r.scheduler, r.steps, r.threads, r.median_us, r.p99_us))
        << "\n";
  }
  // The ratios are against the registry's first sampler at one sample (the plain
  // baseline): the first guiding sampler at one sample, and the largest N of every
  // sampler that draws N candidates of the strong policy alone, against N baselines.
  const std::vector<SamplerInfo>& registry = SamplerRegistry();
  const SamplerBenchRow* base = find(registry.front().name, 1);
  if (!base) return;
  struct Ratio {
    std::string key, label;
    double value;
  };
  std::vector<Ratio> ratios;
  for (const SamplerInfo& info : registry) {
    if (info.traits.guides) {
      if (const SamplerBenchRow* r = find(info.name, 1)) {
        ratios.push_back({fmt::format("{}1_over_{}1", info.name, base->method),
                          fmt::format("{}(1) / {}(1)", info.name, base->method),
                          r->median_us / base->median_us});
        break;
      }
    }
  }
  for (const SamplerInfo& info : registry) {
    if (info.traits.guides || info.traits.needs_weak || info.bench_samples.empty()) continue;
    const int n = *std::max_element(info.bench_samples.begin(), info.bench_samples.end());
    const SamplerBenchRow* r = n > 1 ? find(info.name, n) : nullptr;
    if (!r) continue;
    ratios.push_back({fmt::format("{}{}_over_{}x_{}1", info.name, n, n, base->method),
                      fmt::format("{}({}) / ({} x {}(1))", info.name, n, n, base->method),
                      r->median_us / (n * base->median_us)});
  }
  // Speed-up of every configuration at each further thread budget.
  for (const SamplerBenchRow& r : rows) {
    if (r.threads == first_threads) continue;
    if (const SamplerBenchRow* one = find(r.method, r.samples)) {
      ratios.push_back({fmt::format("{}{}_speedup_{}_threads", r.method, r.samples, r.threads),
                        fmt::format("{}({}) {} / {} threads", r.method, r.samples, first_threads,
                                    r.threads),
                        one->median_us / r.median_us});
    }
  }
  if (ratios.empty()) return;
  if (json) {
    Json line{{"bench", "sampler_ratios"}};
    for (const Ratio& r : ratios) line[r.key] = RoundTo(r.value, 3);
    out << JsonLine(line) << "\n";
    return;
  }
  std::vector<std::string> parts;
  for (const Ratio& r : ratios) parts.push_back(fmt::format("{} = {:.3f}", r.label, r.value));
  out << fmt::format("{}\n", fmt::join(parts, "; "));
}

}  // namespace sgad
