// sgad_test_flood: a misbehaving publisher for the bad-input test. It sends, at a given
// rate, undecodable bytes, observations of the wrong size, with NaN/inf, stale, out of
// order, from a client that does not match the channel, and from an unknown client, then
// waits for the policy's next heartbeat and prints what it sent and the heartbeat's
// counters as one JSON line. Test code only.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/json/json.h"
#include "common/transport/transport.h"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"

namespace {

sgad::observation_t Observation(const std::string& client, int dim, int64_t seq, int step) {
  sgad::observation_t m{};
  m.utime = sgad::NowUtime();
  m.seq = seq;
  m.client_id = client;
  m.task = "push_t";
  m.episode_id = 0;
  m.step = step;
  m.obs_dim = dim;
  m.obs.assign(static_cast<size_t>(dim), 100.0);
  m.wants_chunk = true;
  m.action_horizon = 1;  // a valid h: only the flaws below are refused
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("sgad_test_flood: floods a policy's observation channel with bad input");
  std::string url, victim = "sim0";
  int garbage = 0, wrong_size = 0, nan = 0, mismatch = 0, unknown = 0, stale = 0, out_of_order = 0;
  int obs_dim = 20;
  double rate = 200.0;
  app.add_option("--url", url, "LCM URL")->required();
  app.add_option("--victim", victim, "client whose observation channel is flooded");
  app.add_option("--obs-dim", obs_dim, "the policy's observation size");
  app.add_option("--garbage", garbage, "undecodable messages");
  app.add_option("--wrong-size", wrong_size, "observations of the wrong size");
  app.add_option("--nan", nan, "observations with NaN or inf");
  app.add_option("--mismatch", mismatch, "observations whose client id does not match the channel");
  app.add_option("--unknown", unknown, "observations from an unknown client on its own channel");
  app.add_option("--stale", stale, "observations an hour old");
  app.add_option("--out-of-order", out_of_order, "observations whose seq goes backwards");
  app.add_option("--rate", rate, "messages per second");
  CLI11_PARSE(app, argc, argv);

  sgad::LcmConfig lcm;
  lcm.url = url;
  sgad::Transport transport(lcm);
  const std::string channel = "SGAD_OBS_" + victim;
  std::mt19937_64 rng(1);
  std::vector<std::function<void()>> sends;
  for (int i = 0; i < garbage; ++i) {
    sends.push_back([&] {
      std::vector<uint8_t> bytes(1 + rng() % 200);
      for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
      transport.PublishRaw(channel, bytes.data(), bytes.size());
    });
  }
  for (int i = 0; i < wrong_size; ++i) {
    sends.push_back([&, i] { transport.Publish(channel, Observation(victim, obs_dim + 1 + i % 5, 1000000 + i, 1)); });
  }
  for (int i = 0; i < nan; ++i) {
    sends.push_back([&, i] {
      sgad::observation_t m = Observation(victim, obs_dim, 2000000 + i, 1);
      m.obs[static_cast<size_t>(i) % m.obs.size()] =
          i % 2 ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
      transport.Publish(channel, m);
    });
  }
  for (int i = 0; i < mismatch; ++i) {
    sends.push_back([&, i] { transport.Publish(channel, Observation("intruder", obs_dim, i, 1)); });
  }
  for (int i = 0; i < unknown; ++i) {
    sends.push_back([&, i] { transport.Publish("SGAD_OBS_nobody", Observation("nobody", obs_dim, i, i)); });
  }
  for (int i = 0; i < stale; ++i) {
    sends.push_back([&, i] {
      sgad::observation_t m = Observation(victim, obs_dim, 3000000 + i, 1);
      m.utime -= 3600LL * 1000000;
      transport.Publish(channel, m);
    });
  }
  for (int i = 0; i < out_of_order; ++i) {
    sends.push_back([&] { transport.Publish(channel, Observation(victim, obs_dim, -1, 3)); });
  }
  std::shuffle(sends.begin(), sends.end(), rng);
  // Heartbeats: the first one says the policy listens; the first one published a second
  // after the last bad message has seen all of them.
  int64_t after = 0;
  bool have = false;
  sgad::policy_status_t status;
  transport.Subscribe<sgad::policy_status_t>("SGAD_POLICY_STATUS",
                                             [&](const sgad::policy_status_t& m, const sgad::MessageInfo&) {
                                               if (m.utime > after) {
                                                 status = m;
                                                 have = true;
                                               }
                                             });
  const auto wait_status = [&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!have && std::chrono::steady_clock::now() < deadline) transport.Handle(std::chrono::milliseconds(50));
    return have;
  };
  if (!wait_status()) {
    std::fprintf(stderr, "sgad_test_flood: no policy heartbeat\n");
    return 1;
  }
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = std::chrono::steady_clock::now();
  for (auto& send : sends) {
    std::this_thread::sleep_until(next);
    send();
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
  }
  after = sgad::NowUtime() + 1000000;
  have = false;
  if (!wait_status()) {
    std::fprintf(stderr, "sgad_test_flood: no policy heartbeat\n");
    return 1;
  }
  std::printf("%s\n", sgad::JsonLine(sgad::Json{{"sent", sends.size()},
                                                {"malformed", status.malformed},
                                                {"stale", status.stale},
                                                {"out_of_order", status.out_of_order},
                                                {"unknown_client", status.unknown_client},
                                                {"errors", status.errors},
                                                {"chunks_served", status.chunks_served}})
                          .c_str());
  return 0;
}
