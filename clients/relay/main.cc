// sgad-relay: a seeded user-space network emulator between LCM URLs (clients/relay/relay.h):
// forwards every message heard on one --url to every other, dropping each copy with
// probability --loss (from a generator seeded with --seed) and delaying each by --delay-ms,
// until SIGINT/SIGTERM; then prints its counters as one JSON line. Prints "relay ready"
// once every URL is open.
//   sgad-relay --url udpm://239.255.78.1:7801?ttl=0 --url udpm://239.255.78.2:7802?ttl=0 --delay-ms 50

#include <csignal>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "clients/relay/relay.h"
#include "common/json/json.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "sgad-relay: forwards LCM messages between URLs with seeded loss and a fixed delay (a user-space "
      "netem: put the policy and the simulators on different URLs and the relay between them)");
  std::vector<std::string> urls;
  double loss = 0.0, delay_ms = 0.0;
  uint64_t seed = 1;
  app.add_option("--url", urls, "an LCM URL to forward between (two or more, all different)")->required();
  app.add_option("--loss", loss, "probability of dropping each forwarded copy")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of the loss draws")->capture_default_str();
  app.add_option("--delay-ms", delay_ms, "delay of every forwarded copy, one way, ms")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (urls.size() < 2 || std::set<std::string>(urls.begin(), urls.end()).size() != urls.size()) {
    std::fprintf(stderr, "sgad-relay: give two or more different --url (got %zu, %zu different)\n",
                 urls.size(), std::set<std::string>(urls.begin(), urls.end()).size());
    return 2;
  }
  for (size_t i = 0; i < urls.size(); ++i) {
    for (size_t j = i + 1; j < urls.size(); ++j) {
      const int port = sgad::UdpmPort(urls[i]);
      if (port >= 0 && port == sgad::UdpmPort(urls[j])) {
        std::fprintf(stderr,
                     "sgad-relay: --url %s and --url %s share port %d; LCM 1.3 hears every group on its "
                     "port, so each side needs its own port\n",
                     urls[i].c_str(), urls[j].c_str(), port);
        return 2;
      }
    }
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    std::vector<std::unique_ptr<sgad::Transport>> owned;
    std::vector<sgad::Transport*> ports;
    for (const std::string& url : urls) {
      sgad::LcmConfig c;
      c.url = url;
      c.queue_capacity = 10000;
      owned.push_back(std::make_unique<sgad::Transport>(c));
      ports.push_back(owned.back().get());
    }
    sgad::Relay relay(ports, loss, seed, std::chrono::microseconds(static_cast<int64_t>(delay_ms * 1000)));
    std::printf("relay ready\n");
    std::fflush(stdout);
    while (!g_stop) relay.Pump(std::chrono::milliseconds(20));
    const sgad::RelayStats& s = relay.stats();
    std::printf("%s\n", sgad::JsonLine(sgad::Json{{"received", s.received},
                                                  {"forwarded", s.forwarded},
                                                  {"dropped", s.dropped},
                                                  {"echoes", s.echoes},
                                                  {"early", s.early}})
                            .c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sgad-relay: %s\n", e.what());
    return 1;
  }
}
