// sgad_test_relay: the lossy relay (tests/support/lossy_relay.h) as a process, for the
// loss tests inside private network namespaces. Forwards between every --url given,
// dropping each copy with probability --loss from a generator seeded with --seed, until
// SIGINT/SIGTERM; then prints its counters as one JSON line. Test code only.

#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/json/json.h"
#include "tests/support/lossy_relay.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app("sgad_test_relay: a seeded lossy hub between LCM URLs (test code)");
  std::vector<std::string> urls;
  double loss = 0.0, delay_ms = 0.0;
  uint64_t seed = 1;
  app.add_option("--url", urls, "an LCM URL to forward between (two or more)")->required();
  app.add_option("--loss", loss, "probability of dropping each forwarded copy")->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "seed of the loss draws");
  app.add_option("--delay-ms", delay_ms, "delay of every forwarded copy, ms")->check(CLI::Range(0.0, 10000.0));
  CLI11_PARSE(app, argc, argv);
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
    sgad::testing::LossyRelay relay(ports, loss, seed,
                                    std::chrono::microseconds(static_cast<int64_t>(delay_ms * 1000)));
    std::printf("relay ready\n");
    std::fflush(stdout);
    while (!g_stop) relay.Pump(std::chrono::milliseconds(20));
    const sgad::testing::LossyRelayStats& s = relay.stats();
    std::printf("%s\n", sgad::JsonLine(sgad::Json{{"received", s.received},
                                                  {"forwarded", s.forwarded},
                                                  {"dropped", s.dropped},
                                                  {"echoes", s.echoes}})
                            .c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sgad_test_relay: %s\n", e.what());
    return 1;
  }
}
