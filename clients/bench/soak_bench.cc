#include "clients/bench/soak_bench.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "clients/bench/sampler_bench.h"
#include "common/check/check.h"
#include "common/config/config.h"
#include "common/json/json.h"
#include "common/transport/auth.h"
#include "service/lcm/policy_node.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"

namespace sgad {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kObsDim = 20;
constexpr int kStepsPerDecision = 8;

/// One lockstep client of the soak.
struct SoakClient {
  std::string id;
  int64_t seq = 0;          // seq of the observation in flight
  int64_t episode = 0;      // episode id
  int64_t episode_seed = 0;
  int step = 0;             // control step of the observation in flight
  bool waiting = false;
  Clock::time_point sent;
};

observation_t SoakObservation(const SoakClient& c) {
  observation_t m{};
  m.utime = NowUtime();
  m.seq = c.seq;
  m.client_id = c.id;
  m.task = "push_t";
  m.episode_id = c.episode;
  m.episode_seed = c.episode_seed;
  m.step = c.step;
  m.obs_dim = kObsDim;
  m.obs.resize(kObsDim);
  for (int i = 0; i < kObsDim; ++i) m.obs[static_cast<size_t>(i)] = 100.0 + 10.0 * i + (c.step % 50);
  m.wants_chunk = true;
  m.action_horizon = kStepsPerDecision;
  return m;
}

double Median(std::vector<double> v) { return v.empty() ? 0.0 : Quantile(std::move(v), 0.5); }

}  // namespace

double ResidentMib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  }
  return 0.0;
}

std::string SoakWindow::ToJson() const {
  return JsonLine(Json{{"bench", "soak"},
                       {"window", index},
                       {"chunks_per_s", RoundTo(chunks_per_s, 1)},
                       {"p50_us", RoundTo(p50_us, 1)},
                       {"p99_us", RoundTo(p99_us, 1)},
                       {"rss_mib", RoundTo(rss_mib, 2)},
                       {"rss_max_mib", RoundTo(rss_max_mib, 2)},
                       {"heartbeats", heartbeats},
                       {"resends", resends}});
}

std::string SoakResult::VerdictJson(const SoakOptions& options) const {
  return JsonLine(Json{{"bench", "soak_verdict"},
                       {"clients", options.clients},
                       {"minutes", options.minutes},
                       {"chunks", chunks},
                       {"episodes", episodes},
                       {"rss_window2_mib", RoundTo(windows.size() >= 2 ? windows[1].rss_mib : 0.0, 2)},
                       {"rss_last_mib", RoundTo(windows.empty() ? 0.0 : windows.back().rss_mib, 2)},
                       {"growth_mib", RoundTo(growth_mib, 2)},
                       {"flat", flat},
                       {"auth", options.authenticate},
                       {"auth_dropped", auth_dropped}});
}

SoakResult RunSoak(const SoakOptions& options, bool json, std::ostream& progress) {
  SGAD_THROW_UNLESS(options.clients >= 1, fmt::format("soak: --clients must be >= 1, not {}", options.clients));
  SGAD_THROW_UNLESS(options.window_s >= 1.0, fmt::format("soak: --window-s must be >= 1, not {}", options.window_s));
  SGAD_THROW_UNLESS(options.minutes * 60.0 >= 2 * options.window_s,
                    fmt::format("soak: {} minutes is fewer than two {} s windows", options.minutes, options.window_s));
  SGAD_THROW_UNLESS(options.episode_steps >= kStepsPerDecision,
                    fmt::format("soak: --episode-steps must be >= {}, not {}", kStepsPerDecision,
                                options.episode_steps));
  SGAD_THROW_UNLESS(options.url.rfind("memq://", 0) != 0,
                    "soak: memq:// delivers only within one LCM instance; the service and the clients use one "
                    "each, so run over udpm://");
  const Policy policy = BenchPolicy(options.checkpoint, options.seed, options.scheduler);
  SGAD_THROW_UNLESS(policy.config().obs_dim == kObsDim,
                    fmt::format("soak: the policy observes {} values; the soak sends PushT's {}",
                                policy.config().obs_dim, kObsDim));
  std::string key_path;
  if (options.authenticate) {
    key_path = (std::filesystem::temp_directory_path() / fmt::format("sgad_soak_{}.key", getpid())).string();
    std::filesystem::remove(key_path);
    WriteAuthKeyFile(key_path, false);
  }
  struct RemoveKey {
    std::string path;
    ~RemoveKey() {
      if (!path.empty()) std::filesystem::remove(path);
    }
  } remove_key{key_path};

  PolicyNodeConfig node_config;
  node_config.lcm.url = options.url;
  node_config.lcm.key_file = key_path;
  node_config.server.service_id = "sgad-bench-soak";
  node_config.server.max_batch = 4096;
  Transport service_transport(node_config.lcm);
  PolicyNode node(node_config, service_transport, policy, nullptr, ConfigToYaml(node_config));
  std::atomic<bool> stop{false};
  std::thread service([&] {
    while (!stop.load()) node.SpinOnce(std::chrono::milliseconds(5));
  });
  struct JoinService {
    std::atomic<bool>& stop;
    std::thread& thread;
    ~JoinService() {
      stop = true;
      if (thread.joinable()) thread.join();
    }
  } join{stop, service};

  LcmConfig client_lcm = node_config.lcm;
  client_lcm.queue_capacity = 4096;
  Transport transport(client_lcm);
  std::vector<SoakClient> clients(static_cast<size_t>(options.clients));
  std::map<std::string, SoakClient*> by_id;
  for (int i = 0; i < options.clients; ++i) {
    SoakClient& c = clients[static_cast<size_t>(i)];
    c.id = fmt::format("soak{}", i);
    c.episode_seed = i;
    by_id[c.id] = &c;
  }
  SoakResult result;
  result.episodes = options.clients;
  std::vector<double> latencies;  // this window's
  int64_t window_chunks = 0, window_resends = 0;
  int window_heartbeats = 0;
  SubscribeOptions regex;
  regex.regex = true;
  transport.Subscribe<action_chunk_t>(
      node_config.channels.action_prefix + ".*",
      [&](const action_chunk_t& m, const MessageInfo&) {
        const auto it = by_id.find(m.client_id);
        if (it == by_id.end()) return;
        SoakClient& c = *it->second;
        if (!c.waiting || m.obs_seq != c.seq || m.episode_id != c.episode) return;  // a repeat
        latencies.push_back(std::chrono::duration<double, std::micro>(Clock::now() - c.sent).count());
        c.waiting = false;
        ++c.seq;
        ++window_chunks;
        ++result.chunks;
        c.step += kStepsPerDecision;
        if (c.step >= options.episode_steps) {  // a new episode, new seed
          c.step = 0;
          ++c.episode;
          c.episode_seed += options.clients;
          ++result.episodes;
        }
      },
      regex);
  transport.Subscribe<policy_status_t>(node_config.channels.status,
                                       [&](const policy_status_t&, const MessageInfo&) { ++window_heartbeats; });

  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.minutes * 60.0));
  const auto window = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.window_s));
  auto next_sample = start + std::chrono::seconds(1);
  auto window_end = start + window;
  auto last_progress = start;
  std::vector<double> window_rss;
  int64_t chunks_seen = 0;
  while (Clock::now() < end) {
    const auto now = Clock::now();
    for (SoakClient& c : clients) {
      const bool lost = c.waiting && now - c.sent > std::chrono::seconds(2);
      if (c.waiting && !lost) continue;
      window_resends += lost;
      c.sent = now;
      c.waiting = true;
      transport.Publish(node_config.channels.observation_prefix + c.id, SoakObservation(c));
    }
    transport.Handle(std::chrono::milliseconds(5));
    if (result.chunks > chunks_seen) {
      chunks_seen = result.chunks;
      last_progress = Clock::now();
    }
    if (Clock::now() - last_progress > std::chrono::seconds(30)) {
      throw std::runtime_error(fmt::format("soak: no chunks for 30 s with {} clients at {}", options.clients, options.url));
    }
    if (Clock::now() >= next_sample) {
      const double rss = ResidentMib();
      result.rss_samples_mib.push_back(rss);
      window_rss.push_back(rss);
      next_sample += std::chrono::seconds(1);
    }
    if (Clock::now() >= window_end) {
      SoakWindow w;
      w.index = static_cast<int>(result.windows.size()) + 1;
      w.chunks_per_s = static_cast<double>(window_chunks) / options.window_s;
      w.p50_us = Median(latencies);
      w.p99_us = latencies.empty() ? 0.0 : Quantile(latencies, 0.99);
      w.rss_mib = Median(window_rss);
      w.rss_max_mib = window_rss.empty() ? 0.0 : *std::max_element(window_rss.begin(), window_rss.end());
      w.heartbeats = window_heartbeats;
      w.resends = window_resends;
      result.windows.push_back(w);
      progress << (json ? w.ToJson()
                        : fmt::format("window {:>3}: {:>8.1f} chunks/s, p50 {:>9.1f} us, p99 {:>9.1f} us, RSS "
                                      "{:.2f} MiB (max {:.2f}), {} heartbeats, {} re-sent",
                                      w.index, w.chunks_per_s, w.p50_us, w.p99_us, w.rss_mib, w.rss_max_mib,
                                      w.heartbeats, w.resends))
               << std::endl;
      latencies.clear();
      window_rss.clear();
      window_chunks = window_resends = 0;
      window_heartbeats = 0;
      window_end += window;
    }
  }
  result.auth_dropped = transport.auth_rejections().total() + service_transport.auth_rejections().total();
  SGAD_THROW_UNLESS(result.windows.size() >= 2, "soak: fewer than two windows completed");
  const double base = result.windows[1].rss_mib;
  result.growth_mib = result.windows.back().rss_mib - base;
  result.flat = result.growth_mib <= std::max(options.flat_mib, options.flat_fraction * base);
  return result;
}

void PrintSoakVerdict(const SoakResult& result, const SoakOptions& options, bool json, std::ostream& out) {
  if (json) {
    out << result.VerdictJson(options) << "\n";
    return;
  }
  const double base = result.windows.size() >= 2 ? result.windows[1].rss_mib : 0.0;
  out << fmt::format("soak: {} clients, {} min, {} chunks, {} episodes; RSS window 2 {:.2f} MiB, last {:.2f} MiB: "
                     "{:+.2f} MiB, memory {}{}\n",
                     options.clients, options.minutes, result.chunks, result.episodes, base,
                     result.windows.empty() ? 0.0 : result.windows.back().rss_mib, result.growth_mib,
                     result.flat ? "flat" : "GROWING",
                     options.authenticate ? fmt::format(" (authenticated; {} dropped)", result.auth_dropped) : "");
}

}  // namespace sgad
