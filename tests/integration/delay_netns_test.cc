// The measured inference delay: a realtime simulator behind a relay that delays every
// message one way (user space: this kernel has no netem) reports, with its observations,
// the delay d in control steps that the round trip makes, and the logger records it.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "common/json/json.h"
#include "common/robomimic/robomimic.h"
#include "tests/support/netns_lab.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

/// The simulator's group, and the one the policy and the logger share.
std::string Url(int role) { return fmt::format("udpm://239.255.78.{}:{}?ttl=0", role + 1, 7801 + role); }

/// The delays (steps) the observations of one realtime episode reported, through a relay
/// delaying each message by `one_way_ms`.
std::vector<double> MeasuredDelays(const std::string& ckpt, double one_way_ms, const std::string& name,
                                   std::string* log) {
  NetLab lab;
  lab.AddHost("host");
  const std::string dir = fmt::format("/tmp/sgad_delay_{}_{}", name, getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string hdf5 = dir + "/session.hdf5";
  LabProcess& relay = lab.Spawn("host", {kBinDir + "sgad-relay", "--url", Url(0),
                                         "--url", Url(1), "--delay-ms", fmt::format("{}", one_way_ms)});
  REQUIRE(relay.WaitForOutput("relay ready", std::chrono::seconds(10)));
  LabProcess& policy = lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", "lcm.url=" + Url(1)});
  LabProcess& logger = lab.Spawn("host", {kBinDir + "sgad-logger", "--out", hdf5, "--set", "lcm.url=" + Url(1)});
  // Let the policy and the logger subscribe before the episode starts.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::string out;
  const int rc = lab.Run("host",
                         {kBinDir + "sgad-sim", "--client", "sim0", "--set", "lcm.url=" + Url(0), "--set",
                          "clock=realtime", "--set", "action_horizon=1", "--set", "episodes=1", "--set",
                          "task_config.horizon=40", "--set", "seed=5"},
                         &out, std::chrono::seconds(60));
  logger.WaitForOutput("demo_0 <-", std::chrono::seconds(20));
  logger.Signal(SIGTERM);
  const int logger_rc = logger.Wait(std::chrono::seconds(20));
  policy.Signal(SIGTERM);
  policy.Wait(std::chrono::seconds(10));
  relay.Signal(SIGTERM);
  relay.Wait(std::chrono::seconds(5));
  *log = fmt::format("sim (status {}):\n{}\nlogger (status {}):\n{}\npolicy:\n{}\nrelay:\n{}", rc, out, logger_rc,
                     logger.Output(), policy.Output(), relay.Output());
  INFO(*log);
  REQUIRE(rc == 0);
  REQUIRE(logger_rc == 0);
  const RobomimicReader reader(hdf5);
  REQUIRE(reader.DemoNames().size() == 1);
  const RobomimicEpisode e = reader.ReadEpisode(reader.DemoNames()[0]);
  const RowMatrix& d = e.extras.at("sim").at("delay_steps");
  std::vector<double> delays(d.data(), d.data() + d.size());
  std::filesystem::remove_all(dir);
  return delays;
}

/// The median of the delays after the first `skip` steps (the first chunks' arrival).
double Median(std::vector<double> v, size_t skip) {
  v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(skip, v.size())));
  REQUIRE(!v.empty());
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST_CASE("a realtime simulator measures the injected delay in control steps (+-1)", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_delay");
  // PushT runs at 10 Hz: a step is 100 ms. A chunk answering step s is taken at the first
  // tick after it arrives, so d = floor(round trip / 100 ms). One way 120 ms: a round
  // trip of about 240 ms plus compute, d = 2; no added delay: d = 0 on an idle machine.
  std::string log;
  const std::vector<double> delayed = MeasuredDelays(ckpt, 120.0, "d2", &log);
  {
    INFO(log);
    const double m = Median(delayed, 8);
    INFO("median measured delay " << m);
    CHECK(m >= 1.0);
    CHECK(m <= 3.0);
  }
  const std::vector<double> direct = MeasuredDelays(ckpt, 0.0, "d0", &log);
  {
    INFO(log);
    CHECK(Median(direct, 8) <= 1.0);
  }
  std::remove(ckpt.c_str());
}

TEST_CASE("sgad-rollout's network_delay_ms puts a relay between the policy and the simulators",
          "[netns]") {
  // One realtime PushT episode (10 Hz, h = 1) through a 120 ms one-way delay: the
  // simulators, on their own URL, measure d of about 2 steps, and report it in the
  // episode line; the relay's log shows it forwarded both ways.
  const std::string ckpt = WriteTinyCheckpoint("sgad_delay_rollout");
  const std::string dir = fmt::format("/tmp/sgad_delay_rollout_{}", getpid());
  std::filesystem::remove_all(dir);
  NetLab lab;
  lab.AddHost("host");
  std::string out;
  const int rc = lab.Run("host",
                         {kBinDir + "sgad-rollout", "--checkpoint", ckpt, "--sampler", "random", "--horizon", "1",
                          "--episodes", "1", "--json", "--set", "lcm.url=" + Url(1), "--set", "clock=realtime",
                          "--set", "sims=1", "--set", "network_delay_ms=120", "--set", "sim_url=" + Url(0),
                          "--set", "sim_overrides=[task_config.horizon=40]", "--set", "out_dir=" + dir},
                         &out, std::chrono::seconds(90));
  INFO(out);
  REQUIRE(rc == 0);
  std::ifstream in(dir + "/episodes.jsonl");
  std::string line;
  REQUIRE(std::getline(in, line));
  INFO(line);
  const Json episode = Json::parse(line);
  CHECK(episode.at("delay_steps_mean").get<double>() >= 1.0);
  CHECK(episode.at("delay_steps_max").get<int>() <= 4);
  std::string relay_log;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().filename() == "relay.log") {
      std::ifstream f(entry.path());
      relay_log.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
  }
  INFO(relay_log);
  CHECK(relay_log.find("relay ready") != std::string::npos);
  CHECK(relay_log.find("\"forwarded\":") != std::string::npos);
  std::filesystem::remove_all(dir);
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
