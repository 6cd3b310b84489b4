// Loss changes nothing: lockstep sweeps through a seeded lossy relay (every process on its
// own multicast group, the relay forwarding between them and dropping each copy with
// probability p) give the same episodes as the lossless run, and the logger holds every
// observation of every episode, bit for bit as without loss.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "common/robomimic/robomimic.h"
#include "tests/support/netns_lab.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

/// One multicast group and port per process role: a socket bound to a port hears every
/// group joined on it, so the ports differ too.
std::string Url(int role) { return fmt::format("udpm://239.255.77.{}:{}?ttl=0", role + 1, 7701 + role); }
constexpr int kSims = 0, kPolicy = 1, kLogger = 2, kRollout = 3;

/// What one sweep left: its episode lines (sorted: two simulators finish in any order)
/// and the logger's demos by seed.
struct SweepResult {
  std::vector<std::string> episodes;
  std::map<int64_t, RobomimicEpisode> demos;
  std::string log;  ///< the processes' output, for failure messages
};

SweepResult Sweep(const std::string& ckpt, int h, double loss, const std::string& name,
                  const std::string& key_file = "") {
  NetLab lab;
  lab.AddHost("host");
  const std::string dir = fmt::format("/tmp/sgad_loss_{}_{}", name, getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string hdf5 = dir + "/session.hdf5";
  // With a key every process authenticates what it sends and takes only what verifies;
  // the relay forwards the bytes, trailers included, without a key of its own.
  const auto url = [&](int role) {
    std::vector<std::string> args = {"--set", "lcm.url=" + Url(role)};
    if (!key_file.empty()) args.insert(args.end(), {"--set", "lcm.key_file=" + key_file});
    return args;
  };
  const auto with = [](std::vector<std::string> argv, const std::vector<std::string>& more) {
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
  };

  LabProcess& relay = lab.Spawn("host", {kBinDir + "sgad-relay", "--url",
                                         Url(kSims), "--url", Url(kPolicy), "--url", Url(kLogger), "--url",
                                         Url(kRollout), "--loss", fmt::format("{}", loss), "--seed", "7"});
  REQUIRE(relay.WaitForOutput("relay ready", std::chrono::seconds(10)));
  lab.Spawn("host", with({kBinDir + "sgad-policy", "--checkpoint", ckpt}, url(kPolicy)));
  LabProcess& logger =
      lab.Spawn("host", with({kBinDir + "sgad-logger", "--out", hdf5, "--set", "fill_request_s=0.1"}, url(kLogger)));
  std::vector<LabProcess*> sims;
  for (const char* id : {"sim0", "sim1"}) {
    sims.push_back(&lab.Spawn("host", with({kBinDir + "sgad-sim", "--client", id, "--set", "episodes=0", "--set",
                                            "end_ack_from=[rollout,logger]", "--set", "resend_period_s=0.05",
                                            "--set", "end_resend_s=0.1"},
                                           url(kSims))));
  }
  std::string out;
  const int rc = lab.Run(
      "host",
      with({kBinDir + "sgad-rollout", "--set", "spawn=false", "--set", "clients=[sim0,sim1]", "--checkpoint", ckpt,
            "--sampler", "selfgad:beta=10", "--horizon", std::to_string(h), "--episodes", "4", "--set",
            "sim_overrides=[task_config.horizon=16]", "--set", "command_resend_s=0.3", "--set", "resume=false",
            "--out-dir", dir, "--json"},
           url(kRollout)),
      &out, std::chrono::seconds(100));
  // As sgad-rollout does with the processes it starts: the logger stops once the
  // simulators have their acknowledgements, i.e. once it wrote every episode.
  logger.WaitForOutput("demo_3 <-", std::chrono::seconds(20));
  logger.Signal(SIGTERM);
  const int logger_rc = logger.Wait(std::chrono::seconds(20));
  relay.Signal(SIGTERM);
  relay.Wait(std::chrono::seconds(5));
  SweepResult r;
  r.log = fmt::format("rollout (status {}):\n{}\nlogger (status {}):\n{}\nrelay:\n{}\nsim0:\n{}\nsim1:\n{}", rc,
                      out, logger_rc, logger.Output(), relay.Output(), sims[0]->Output(), sims[1]->Output());
  INFO(r.log);
  REQUIRE(rc == 0);
  REQUIRE(logger_rc == 0);
  CHECK(logger.Output().find(" 0 written with observations missing") != std::string::npos);
  std::ifstream in(dir + "/episodes.jsonl");
  for (std::string line; std::getline(in, line);) r.episodes.push_back(line);
  std::sort(r.episodes.begin(), r.episodes.end());
  const RobomimicReader reader(hdf5);
  for (const std::string& demo : reader.DemoNames()) {
    RobomimicEpisode e = reader.ReadEpisode(demo);
    const int64_t seed = std::get<int64_t>(e.attributes.at("seed"));
    CHECK(r.demos.count(seed) == 0);  // every episode once
    r.demos.emplace(seed, std::move(e));
  }
  std::filesystem::remove_all(dir);
  return r;
}

/// The demos hold the same observations, actions, rewards, states and outcomes.
void CheckSameDemos(const SweepResult& lossy, const SweepResult& clean) {
  INFO(lossy.log);
  REQUIRE(lossy.demos.size() == clean.demos.size());
  for (const auto& [seed, want] : clean.demos) {
    INFO("seed " << seed);
    REQUIRE(lossy.demos.count(seed) == 1);
    const RobomimicEpisode& got = lossy.demos.at(seed);
    CHECK(got.actions == want.actions);
    CHECK(got.rewards == want.rewards);
    CHECK(got.states == want.states);
    CHECK(got.dones == want.dones);
    for (const auto& [key, m] : want.obs) CHECK(got.obs.at(key) == m);
    CHECK(got.extras.at("sim").at("held") == want.extras.at("sim").at("held"));
    for (const char* a : {"score", "success", "held_steps", "missing_observations", "end_event"}) {
      INFO(a);
      CHECK(got.attributes.at(a) == want.attributes.at(a));
    }
  }
}

/// The lossless sweep at `h`, then the sweeps at 10% and 30% loss against it.
void CheckLossChangesNothing(int h) {
  const std::string ckpt = WriteTinyCheckpoint(fmt::format("sgad_loss_h{}", h));
  const SweepResult clean = Sweep(ckpt, h, 0.0, fmt::format("clean_h{}", h));
  REQUIRE(clean.episodes.size() == 4);
  REQUIRE(clean.demos.size() == 4);
  for (const auto& [seed, demo] : clean.demos) {
    CHECK(demo.NumSamples() == 16);
    CHECK(demo.attributes.at("missing_observations") == AttributeValue(int64_t{0}));
    CHECK(demo.attributes.at("held_steps") == AttributeValue(int64_t{0}));
  }
  for (double loss : {0.1, 0.3}) {
    INFO("loss " << loss);
    const SweepResult lossy = Sweep(ckpt, h, loss, fmt::format("loss{}_h{}", loss, h));
    INFO(lossy.log);
    CHECK(lossy.episodes == clean.episodes);  // episodes.jsonl: the same lines
    CheckSameDemos(lossy, clean);
  }
  std::remove(ckpt.c_str());
}

}  // namespace

// h = 8: most observations ask for no chunk, so only their carried history tells the
// policy what the simulator saw.
TEST_CASE("a lockstep sweep at h=8 under 10% and 30% loss gives the lossless episodes, all logged", "[netns]") {
  CheckLossChangesNothing(8);
}

TEST_CASE("a lockstep sweep at h=1 under 10% and 30% loss gives the lossless episodes, all logged", "[netns]") {
  CheckLossChangesNothing(1);
}

// Every message authenticated (the re-sent ones, acknowledgements and fills too): loss
// still changes nothing, and nothing that crossed the relay is refused as a replay.
TEST_CASE("with a deployment key, a sweep under 30% loss gives the lossless episodes", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_loss_key");
  const std::string key = fmt::format("/tmp/sgad_loss_{}.key", getpid());
  std::remove(key.c_str());
  std::string out;
  REQUIRE(RunCommand({kBinDir + "sgad-keygen", "--out", key}, &out) == 0);
  const SweepResult clean = Sweep(ckpt, 8, 0.0, "key_clean");
  const SweepResult keyed = Sweep(ckpt, 8, 0.3, "key_loss", key);
  INFO(keyed.log);
  CHECK(keyed.episodes == clean.episodes);
  CheckSameDemos(keyed, clean);
  CHECK(keyed.log.find("lcm auth: dropped") == std::string::npos);  // nothing refused
  std::remove(key.c_str());
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
