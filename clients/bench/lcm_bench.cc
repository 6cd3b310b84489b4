#include "clients/bench/lcm_bench.h"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <ostream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "clients/bench/sampler_bench.h"
#include "common/config/config.h"
#include "common/json/json.h"
#include "service/lcm/policy_node.h"
#include "service/samplers/sampler.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/observation_t.hpp"

namespace sgad {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kObsDim = 20;
constexpr int kStepsPerDecision = 8;

/// One lockstep client of the benchmark.
struct BenchClient {
  std::string id;
  int64_t index = 0;      // seeds its episode
  int64_t seq = 0;        // seq of the observation in flight
  int decisions = 0;      // chunks received
  bool waiting = false;   // an observation is in flight
  Clock::time_point sent;
};

observation_t BenchObservation(const BenchClient& c, int step) {
  observation_t m{};
  m.utime = NowUtime();
  m.seq = c.seq;
  m.client_id = c.id;
  m.task = "push_t";
  m.episode_id = 0;
  m.episode_seed = c.index;
  m.step = step;
  m.obs_dim = kObsDim;
  m.obs.resize(kObsDim);
  for (int i = 0; i < kObsDim; ++i) m.obs[static_cast<size_t>(i)] = 100.0 + 10.0 * i + step;
  m.wants_chunk = true;
  m.action_horizon = kStepsPerDecision;
  return m;
}

}  // namespace

std::string LcmBenchRow::ToJson(const std::string& url) const {
  return JsonLine(Json{{"bench", "lcm"},
                       {"clients", clients},
                       {"median_us", RoundTo(median_us, 1)},
                       {"p99_us", RoundTo(p99_us, 1)},
                       {"chunks_per_s", RoundTo(chunks_per_s, 1)},
                       {"sampler_us", RoundTo(sampler_us, 1)},
                       {"transport_us", RoundTo(median_us - sampler_us, 1)},
                       {"batch_mean", RoundTo(batch_mean, 2)},
                       {"url", url}});
}

void EnterPrivateNetwork() {
  if (unshare(CLONE_NEWNET) != 0) {
    throw std::runtime_error(
        "cannot create a private network namespace (needs root): udpm traffic must not leave this "
        "machine. Run as root, or pass --no-isolate inside a namespace you made (e.g. unshare -n)");
  }
  if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0) {
    throw std::runtime_error("cannot set up lo and a multicast route in the private namespace (iproute2?)");
  }
}

std::vector<LcmBenchRow> RunLcmBench(const LcmBenchOptions& options) {
  if (options.clients.empty() || options.decisions < 1) {
    throw std::invalid_argument("lcm bench: no client counts or decisions to measure");
  }
  for (int n : options.clients) {
    if (n < 1) throw std::invalid_argument(fmt::format("lcm bench: client count {} < 1", n));
  }
  if (options.url.rfind("memq://", 0) == 0) {
    throw std::invalid_argument(
        "lcm bench: memq:// delivers only within one LCM instance; the service and the clients "
        "use one each, so measure over udpm://");
  }
  const Policy policy = BenchPolicy(options.checkpoint, options.seed, options.scheduler);
  if (policy.config().obs_dim != kObsDim) {
    throw std::invalid_argument(fmt::format("lcm bench: the policy observes {} values; the bench sends PushT's {}",
                                            policy.config().obs_dim, kObsDim));
  }
  PolicyNodeConfig node_config;
  node_config.lcm.url = options.url;
  node_config.server.service_id = "sgad-bench";
  node_config.server.max_batch = 4096;
  Transport service_transport(node_config.lcm);
  PolicyNode node(node_config, service_transport, policy, nullptr, ConfigToYaml(node_config));
  std::atomic<bool> stop{false};
  std::atomic<int64_t> served{0}, spins_with_chunks{0};
  std::thread service([&] {
    while (!stop.load()) {
      const int n = node.SpinOnce(std::chrono::milliseconds(5));
      if (n > 0) {
        served += n;
        ++spins_with_chunks;
      }
    }
  });

  std::vector<LcmBenchRow> rows;
  try {
    LcmConfig client_lcm;
    client_lcm.url = options.url;
    client_lcm.queue_capacity = 4096;
    Transport transport(client_lcm);
    std::map<std::string, BenchClient*> by_id;
    std::vector<double> latencies;
    bool timing = false;
    SubscribeOptions regex;
    regex.regex = true;
    transport.Subscribe<action_chunk_t>(
        node_config.channels.action_prefix + ".*",
        [&](const action_chunk_t& m, const MessageInfo&) {
          const auto it = by_id.find(m.client_id);
          if (it == by_id.end()) return;
          BenchClient& c = *it->second;
          if (!c.waiting || m.obs_seq != c.seq) return;  // a repeat of an earlier answer
          const auto now = Clock::now();
          if (timing) latencies.push_back(std::chrono::duration<double, std::micro>(now - c.sent).count());
          c.waiting = false;
          ++c.decisions;
          ++c.seq;
        },
        regex);

    for (int n : options.clients) {
      std::vector<BenchClient> clients(static_cast<size_t>(n));
      by_id.clear();
      for (int i = 0; i < n; ++i) {
        clients[static_cast<size_t>(i)].id = fmt::format("bench{}_{}", n, i);
        clients[static_cast<size_t>(i)].index = i;
        by_id[clients[static_cast<size_t>(i)].id] = &clients[static_cast<size_t>(i)];
      }
      latencies.clear();
      const int total = options.warmup + options.decisions;
      const int64_t served_before = served.load(), spins_before = spins_with_chunks.load();
      Clock::time_point timed_start{};
      int timed_chunks = 0;
      auto last_progress = Clock::now();
      while (true) {
        bool all_done = true;
        for (BenchClient& c : clients) {
          if (c.decisions >= total) continue;
          all_done = false;
          const bool lost = c.waiting && Clock::now() - c.sent > std::chrono::seconds(2);
          if (c.waiting && !lost) continue;
          if (!timing && c.decisions >= options.warmup &&
              std::all_of(clients.begin(), clients.end(),
                          [&](const BenchClient& o) { return o.decisions >= options.warmup && !o.waiting; })) {
            timing = true;
            timed_start = Clock::now();
          }
          c.sent = Clock::now();
          c.waiting = true;
          transport.Publish(node_config.channels.observation_prefix + c.id, BenchObservation(c, c.decisions * kStepsPerDecision));
        }
        if (all_done) break;
        const int before = static_cast<int>(latencies.size());
        transport.Handle(std::chrono::milliseconds(20));
        if (static_cast<int>(latencies.size()) > before) last_progress = Clock::now();
        if (Clock::now() - last_progress > std::chrono::seconds(30)) {
          throw std::runtime_error(fmt::format("lcm bench: no chunks for 30 s with {} clients at {}", n, options.url));
        }
      }
      timed_chunks = static_cast<int>(latencies.size());
      const double wall = std::chrono::duration<double>(Clock::now() - timed_start).count();
      timing = false;

      LcmBenchRow row;
      row.clients = n;
      row.median_us = Quantile(latencies, 0.5);
      row.p99_us = Quantile(latencies, 0.99);
      row.chunks_per_s = wall > 0 ? timed_chunks / wall : 0.0;
      const int64_t spins = spins_with_chunks.load() - spins_before;
      row.batch_mean = spins > 0 ? static_cast<double>(served.load() - served_before) / static_cast<double>(spins) : 0.0;
      // The same decisions in-process: one batch of n requests, as the service would run it.
      const Sampler sampler(node_config.server.sampler, policy);
      std::vector<SamplerRequest> requests;
      for (int i = 0; i < n; ++i) {
        Eigen::MatrixXd history(kObsDim, policy.config().obs_horizon);
        for (int k = 0; k < history.cols(); ++k) {
          for (int d = 0; d < kObsDim; ++d) history(d, k) = 100.0 + 10.0 * d + i;
        }
        requests.push_back(SamplerRequest{history, nullptr, static_cast<uint64_t>(i)});
      }
      std::vector<double> in_process;
      const int reps = std::max(5, std::min(options.decisions, 200 / n + 5));
      for (int r = 0; r < reps + 1; ++r) {
        const auto t0 = Clock::now();
        sampler.Decide(requests);
        if (r > 0) in_process.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      }
      row.sampler_us = Quantile(in_process, 0.5);
      rows.push_back(row);
    }
  } catch (...) {
    stop = true;
    service.join();
    throw;
  }
  stop = true;
  service.join();
  return rows;
}

void PrintLcmBench(const std::vector<LcmBenchRow>& rows, const std::string& url, bool json, std::ostream& out) {
  for (const LcmBenchRow& r : rows) {
    if (json) {
      out << r.ToJson(url) << "\n";
    } else {
      out << fmt::format("{:>3} clients: obs->chunk median {:>9.1f} us, p99 {:>9.1f} us, {:>7.1f} chunks/s; "
                         "in-process batch {:>9.1f} us (transport {:.1f} us), {:.1f} decisions per batch\n",
                         r.clients, r.median_us, r.p99_us, r.chunks_per_s, r.sampler_us,
                         r.median_us - r.sampler_us, r.batch_mean);
    }
  }
}

}  // namespace sgad
