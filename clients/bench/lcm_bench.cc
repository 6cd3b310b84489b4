#include "clients/bench/lcm_bench.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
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
#include "common/stats/stats.h"
#include "service/lcm/policy_node.h"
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

/// What one timed request measured, microseconds (batch: decisions).
struct Sample {
  double end_to_end_us = 0, compute_us = 0, queue_us = 0;
  double to_service_send_wait_us = 0, to_client_us = 0;  // see LcmBenchRow
  int batch = 0;
  int round = 0;   // timed round, from 0
  int client = 0;  // client index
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

/// The 1-minute load average, or 0 if /proc/loadavg is not readable.
double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = 0;
  in >> load;
  return in ? load : 0.0;
}

/// The row of `n` clients from the timed requests and their wall time, seconds.
LcmBenchRow Summarize(int n, const std::vector<Sample>& samples, double wall_s) {
  SGAD_DEMAND(!samples.empty() && wall_s > 0);
  std::vector<double> e2e, compute, overhead, queue, to_service_send_wait, to_client;
  double batch_sum = 0;
  int whole = 0;
  LcmBenchRow row;
  row.clients = n;
  row.chunks = static_cast<int>(samples.size());
  row.batch_min = samples[0].batch;
  for (const Sample& s : samples) {
    e2e.push_back(s.end_to_end_us);
    compute.push_back(s.compute_us);
    overhead.push_back(s.end_to_end_us - s.compute_us);
    queue.push_back(s.queue_us);
    to_service_send_wait.push_back(s.to_service_send_wait_us);
    to_client.push_back(s.to_client_us);
    batch_sum += s.batch;
    row.batch_min = std::min(row.batch_min, s.batch);
    row.batch_max = std::max(row.batch_max, s.batch);
    if (s.batch >= n) ++whole;
  }
  row.median_us = Quantile(e2e, 0.5);
  row.p99_us = Quantile(e2e, 0.99);
  row.compute_median_us = Quantile(compute, 0.5);
  row.overhead_median_us = Quantile(overhead, 0.5);
  row.overhead_p99_us = Quantile(overhead, 0.99);
  row.queue_median_us = Quantile(queue, 0.5);
  row.to_service_send_wait_median_us = Quantile(to_service_send_wait, 0.5);
  row.to_client_median_us = Quantile(to_client, 0.5);
  row.chunks_per_s = static_cast<double>(samples.size()) / wall_s;
  row.batch_mean = batch_sum / static_cast<double>(samples.size());
  row.whole_rounds = static_cast<double>(whole) / static_cast<double>(samples.size());
  row.load1 = LoadAverage();
  return row;
}

/// Appends one JSON line per timed request to `path` (emptied when the command starts; see
/// LcmBenchOptions::samples_path).
void WriteSamples(const std::string& path, int n, const std::string& receive, const std::string& send,
                  int lanes, const std::string& chunk_url, const std::vector<Sample>& samples) {
  std::ofstream out(path, std::ios::app);
  SGAD_THROW_UNLESS(out.good(), fmt::format("lcm bench: cannot open --samples file '{}'", path));
  for (const Sample& s : samples) {
    out << JsonLine(Json{{"clients", n},
                         {"receive", receive},
                         {"send", send},
                         {"publish_lanes", lanes},
                         {"chunk_url", chunk_url},
                         {"round", s.round},
                         {"client", s.client},
                         {"end_to_end_us", RoundTo(s.end_to_end_us, 1)},
                         {"compute_us", s.compute_us},
                         {"queue_us", s.queue_us},
                         {"to_service_send_wait_us", RoundTo(s.to_service_send_wait_us, 1)},
                         {"to_client_us", s.to_client_us},
                         {"batch", s.batch}})
        << "\n";
  }
  SGAD_THROW_UNLESS(out.good(), fmt::format("lcm bench: writing --samples file '{}' failed", path));
}

/// One publish-lane setting: a service with `lanes` send lanes, every client count.
std::vector<LcmBenchRow> RunWithLanes(const LcmBenchOptions& options, const Policy& policy, int lanes,
                                      const std::string& receive, const std::string& send);

}  // namespace

std::string LcmBenchRow::ToJson(const std::string& url) const {
  return JsonLine(Json{{"bench", "lcm"},
                       {"clients", clients},
                       {"chunks", chunks},
                       {"median_us", RoundTo(median_us, 1)},
                       {"p99_us", RoundTo(p99_us, 1)},
                       {"compute_median_us", RoundTo(compute_median_us, 1)},
                       {"overhead_median_us", RoundTo(overhead_median_us, 1)},
                       {"overhead_p99_us", RoundTo(overhead_p99_us, 1)},
                       {"queue_median_us", RoundTo(queue_median_us, 1)},
                       {"to_service_send_wait_median_us", RoundTo(to_service_send_wait_median_us, 1)},
                       {"to_client_median_us", RoundTo(to_client_median_us, 1)},
                       {"chunks_per_s", RoundTo(chunks_per_s, 1)},
                       {"batch_mean", RoundTo(batch_mean, 2)},
                       {"batch_min", batch_min},
                       {"batch_max", batch_max},
                       {"whole_rounds", RoundTo(whole_rounds, 3)},
                       {"load1", RoundTo(load1, 2)},
                       {"publish_lanes", publish_lanes},
                       {"receive", receive},
                       {"send", send},
                       {"chunk_url", chunk_url.empty() ? url : chunk_url},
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
  SGAD_THROW_UNLESS(!options.clients.empty(), "lcm bench: no client counts to measure");
  SGAD_THROW_UNLESS(options.decisions >= 1,
                    fmt::format("lcm bench: decisions is {}, must be >= 1", options.decisions));
  SGAD_THROW_UNLESS(options.warmup >= 0, fmt::format("lcm bench: warmup is {}, must be >= 0", options.warmup));
  SGAD_THROW_UNLESS(options.chunk_timeout_ms >= 1,
                    fmt::format("lcm bench: chunk timeout is {} ms, must be >= 1", options.chunk_timeout_ms));
  SGAD_THROW_UNLESS(options.drop_every >= 0,
                    fmt::format("lcm bench: drop_every is {}, must be >= 0", options.drop_every));
  for (int n : options.clients) {
    SGAD_THROW_UNLESS(n >= 1, fmt::format("lcm bench: client count {} < 1", n));
  }
  if (!options.chunk_url.empty()) {
    SGAD_THROW_UNLESS(options.chunk_url.rfind("udpm://", 0) == 0 && UdpmPort(options.chunk_url) >= 0,
                      fmt::format("lcm bench: --chunk-url '{}' is not a udpm://group:port URL", options.chunk_url));
    const std::string url = ResolveLcmUrl(options.url);
    SGAD_THROW_UNLESS(url.rfind("udpm://", 0) == 0 && UdpmPort(url) != UdpmPort(options.chunk_url),
                      fmt::format("lcm bench: --chunk-url '{}' needs a udpm:// --url on another port (--url is "
                                  "'{}'; LCM 1.3 hears every group on its port)",
                                  options.chunk_url, url));
  }
  SGAD_THROW_UNLESS(options.url.rfind("memq://", 0) != 0,
                    "lcm bench: memq:// delivers only within one LCM instance; the service and the "
                    "clients use one each, so measure over udpm://");
  const Policy policy = BenchPolicy(options.checkpoint, options.seed, options.scheduler);
  SGAD_THROW_UNLESS(policy.config().obs_dim == kObsDim,
                    fmt::format("lcm bench: the policy observes {} values; the bench sends PushT's {}",
                                policy.config().obs_dim, kObsDim));
  for (int lanes : options.publish_lanes) {
    SGAD_THROW_UNLESS(lanes >= 1 && lanes <= 16,
                      fmt::format("lcm bench: publish lanes {} is not in 1..16", lanes));
  }
  SGAD_THROW_UNLESS(!options.receive.empty(), "lcm bench: no receive mode to measure");
  for (const std::string& receive : options.receive) {
    SGAD_THROW_UNLESS(receive == "lcm" || receive == "direct",
                      fmt::format("lcm bench: receive mode '{}' is not one of lcm, direct", receive));
  }
  SGAD_THROW_UNLESS(!options.send.empty(), "lcm bench: no send mode to measure");
  for (const std::string& send : options.send) {
    SGAD_THROW_UNLESS(send == "lcm" || send == "direct",
                      fmt::format("lcm bench: send mode '{}' is not one of lcm, direct", send));
  }
  const bool one_lane = std::find(options.publish_lanes.begin(), options.publish_lanes.end(), 1) !=
                        options.publish_lanes.end();
  const bool lcm_send = std::find(options.send.begin(), options.send.end(), "lcm") != options.send.end();
  SGAD_THROW_UNLESS(one_lane || lcm_send,
                    "lcm bench: send 'direct' sends on one socket, so it is measured with publish lanes 1 "
                    "only; add 1 to --publish-lanes or lcm to --send");
  if (!options.samples_path.empty()) {
    // One run per file: emptied (and checked writable) before anything is measured.
    std::ofstream out(options.samples_path, std::ios::trunc);
    SGAD_THROW_UNLESS(out.good(), fmt::format("lcm bench: cannot write --samples file '{}'", options.samples_path));
  }
  std::vector<LcmBenchRow> rows;
  for (const std::string& receive : options.receive) {
    for (const std::string& send : options.send) {
      for (int lanes : options.publish_lanes) {
        if (send == "direct" && lanes != 1) continue;  // direct sends on one socket
        for (LcmBenchRow& row : RunWithLanes(options, policy, lanes, receive, send)) rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

namespace {

std::vector<LcmBenchRow> RunWithLanes(const LcmBenchOptions& options, const Policy& policy, int lanes,
                                      const std::string& receive, const std::string& send) {
  PolicyNodeConfig node_config;
  node_config.lcm.url = options.url;
  node_config.lcm.receive = receive;
  node_config.lcm.send = send;
  node_config.lcm.queue_capacity = 4096;
  node_config.lcm.publish_lanes = lanes;
  node_config.lcm.publish_url = options.chunk_url;
  node_config.server.service_id = "sgad-bench";
  node_config.server.max_batch = options.max_batch;
  Transport service_transport(node_config.lcm);
  PolicyNode node(node_config, service_transport, policy, nullptr, ConfigToYaml(node_config));
  std::atomic<bool> stop{false};
  std::thread service([&] {
    while (!stop.load()) node.SpinOnce(std::chrono::milliseconds(5));
  });

  std::vector<LcmBenchRow> rows;
  try {
    LcmConfig client_lcm;
    client_lcm.url = options.chunk_url.empty() ? options.url : options.chunk_url;
    if (!options.chunk_url.empty()) client_lcm.publish_url = service_transport.url();
    client_lcm.queue_capacity = 4096;
    client_lcm.receive = receive;
    client_lcm.send = send;
    Transport transport(client_lcm);
    std::map<std::string, BenchClient*> by_id;
    std::vector<Sample> samples;
    bool timing = false;
    int64_t received = 0;  // chunks for our clients, for the drop hook
    std::string bad_chunk;  // why a chunk was unusable, if one was
    SubscribeOptions regex;
    regex.regex = true;
    transport.Subscribe<action_chunk_t>(
        node_config.channels.action_prefix + ".*",
        [&](const action_chunk_t& m, const MessageInfo&) {
          const auto it = by_id.find(m.client_id);
          if (it == by_id.end()) return;
          if (options.drop_every > 0 && ++received % options.drop_every == 0) return;  // "lost"
          BenchClient& c = *it->second;
          if (!c.waiting || m.obs_seq != c.seq) return;  // a repeat of an earlier answer
          const auto now = Clock::now();
          const int64_t now_utime = NowUtime();
          if (m.compute_us <= 0 || m.batch_size < 1) {
            bad_chunk = fmt::format("the chunk for '{}' reports compute_us {} and batch_size {}; "
                                    "the service must report its compute time",
                                    m.client_id, m.compute_us, m.batch_size);
          }
          if (timing) {
            Sample s;
            s.end_to_end_us = std::chrono::duration<double, std::micro>(now - c.sent).count();
            s.compute_us = static_cast<double>(m.compute_us);
            s.queue_us = static_cast<double>(m.queue_us);
            s.to_client_us = static_cast<double>(now_utime - m.utime);  // one host, one clock
            s.to_service_send_wait_us = s.end_to_end_us - s.to_client_us - s.queue_us - s.compute_us;
            s.batch = m.batch_size;
            s.round = c.decisions - options.warmup;
            s.client = static_cast<int>(c.index);
            samples.push_back(s);
          }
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
      // Reserved whole: growing it inside the chunk handler copied every sample so far at
      // rounds 32, 64 and 128, and those were the slowest rounds of a run.
      samples.clear();
      samples.reserve(static_cast<size_t>(n) * static_cast<size_t>(options.decisions));
      Clock::time_point timed_start{};
      const auto timeout = std::chrono::milliseconds(options.chunk_timeout_ms);
      for (int round = 0; round < options.warmup + options.decisions; ++round) {
        if (round == options.warmup) {
          timing = true;
          timed_start = Clock::now();
        }
        // Every client asks at once, then each waits for its chunk. One publish per client,
        // as from separate robots, in both send modes (sent from one thread, the first waits
        // at the service for the last: the queue). (Batching the round's observations into
        // one sendmmsg was tried: it split about one round in a hundred, the first
        // observation served alone and the rest a millisecond or more later.)
        for (BenchClient& c : clients) {
          c.sent = Clock::now();
          c.waiting = true;
          transport.Publish(node_config.channels.observation_prefix + c.id,
                            BenchObservation(c, c.decisions * kStepsPerDecision));
        }
        const auto round_start = clients.front().sent;
        while (std::any_of(clients.begin(), clients.end(), [](const BenchClient& c) { return c.waiting; })) {
          const auto left = round_start + timeout - Clock::now();
          if (left <= Clock::duration::zero()) {
            int lost = 0;
            std::string first;
            for (const BenchClient& c : clients) {
              if (!c.waiting) continue;
              if (lost++ == 0) first = fmt::format("'{}', observation seq {}", c.id, c.seq);
            }
            throw std::runtime_error(fmt::format(
                "lcm bench: {} of {} chunks lost or later than {} ms with {} clients (round {}, first: {}) "
                "at {}; no result is reported",
                lost, n, options.chunk_timeout_ms, n, round, first,
                options.chunk_url.empty() ? service_transport.url()
                                          : service_transport.url() + " (chunks on " + options.chunk_url + ")"));
          }
          transport.Handle(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(left) +
                                        std::chrono::milliseconds(1),
                                    std::chrono::milliseconds(20)));
          if (!bad_chunk.empty()) throw std::runtime_error("lcm bench: " + bad_chunk);
        }
      }
      timing = false;
      const double wall = std::chrono::duration<double>(Clock::now() - timed_start).count();
      if (!options.samples_path.empty()) WriteSamples(options.samples_path, n, receive, send, lanes, options.chunk_url, samples);
      rows.push_back(Summarize(n, samples, wall));
      rows.back().publish_lanes = service_transport.publish_lanes();
      rows.back().receive = receive;
      rows.back().send = send;
      rows.back().chunk_url = options.chunk_url;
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

}  // namespace

std::string SyscallCost::ToJson() const {
  return JsonLine(Json{{"bench", "syscall"},
                       {"null_syscall_us", RoundTo(null_syscall_us, 3)},
                       {"udp_send_recv_us", RoundTo(udp_send_recv_us, 3)}});
}

SyscallCost MeasureSyscallCost() {
  // Median of rounds, so one descheduled round does not set the figure.
  constexpr int kRounds = 7, kCalls = 20000, kDatagrams = 5000;
  const auto per_call_us = [](Clock::time_point start, int calls) {
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count() / calls;
  };
  std::vector<double> null_us, udp_us;
  for (int r = 0; r < kRounds; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < kCalls; ++i) syscall(SYS_getppid);
    null_us.push_back(per_call_us(start, kCalls));
  }
  const int tx = socket(AF_INET, SOCK_DGRAM, 0), rx = socket(AF_INET, SOCK_DGRAM, 0);
  const auto close_both = [&] {
    if (tx >= 0) close(tx);
    if (rx >= 0) close(rx);
  };
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = 0;  // any free port
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  if (tx < 0 || rx < 0 || bind(rx, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(rx, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const std::string why = std::strerror(errno);
    close_both();
    throw std::runtime_error("lcm bench: cannot open a loopback UDP socket to time system calls: " + why);
  }
  std::vector<char> buf(400, 0);
  for (int r = 0; r < kRounds; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < kDatagrams; ++i) {
      if (sendto(tx, buf.data(), buf.size(), 0, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0 ||
          recv(rx, buf.data(), buf.size(), 0) < 0) {
        const std::string why = std::strerror(errno);
        close_both();
        throw std::runtime_error("lcm bench: a loopback UDP datagram failed: " + why);
      }
    }
    udp_us.push_back(per_call_us(start, kDatagrams));
  }
  close_both();
  return SyscallCost{Quantile(null_us, 0.5), Quantile(udp_us, 0.5)};
}

void PrintLcmBench(const SyscallCost& cost, const std::vector<LcmBenchRow>& rows,
                   const std::string& url, bool json, std::ostream& out) {
  if (json) {
    out << cost.ToJson() << "\n";
  } else {
    out << fmt::format("system calls: null {:.3f} us, loopback UDP datagram sent and received {:.3f} us\n",
                       cost.null_syscall_us, cost.udp_send_recv_us);
  }
  for (const LcmBenchRow& r : rows) {
    if (json) {
      out << r.ToJson(url) << "\n";
    } else {
      out << fmt::format("{:>3} clients: obs->chunk median {:>8.1f} us, p99 {:>8.1f} us; compute {:>8.1f} us; "
                         "overhead median {:>7.1f} us, p99 {:>7.1f} us; {:>7.1f} chunks/s; "
                         "{:.1f} decisions per batch ({}..{}, {:.0f}% whole rounds); {} publish lane(s); "
                         "receive {}, send {}{}\n",
                         r.clients, r.median_us, r.p99_us, r.compute_median_us, r.overhead_median_us,
                         r.overhead_p99_us, r.chunks_per_s, r.batch_mean, r.batch_min, r.batch_max,
                         100 * r.whole_rounds, r.publish_lanes, r.receive, r.send,
                         r.chunk_url.empty() ? "" : "; chunks on " + r.chunk_url);
    }
  }
}

}  // namespace sgad
