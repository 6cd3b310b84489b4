// Hostile packets over udpm: while a sweep runs, a separate publisher sends every wire
// finding (hostile string and array lengths of every message type on every channel, a
// chunk of 2^26 empty rows, an episode whose last observation has obs_dim 0) to the
// policy, a simulator, the logger and the rollout runner. Every process keeps serving:
// the sweep completes, and each process counts what it refused.

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include <catch2/catch.hpp>

#include "tests/support/netns_lab.h"
#include "tests/support/output_lines.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

const std::string kHostile = std::string(SGAD_BINARY_DIR) + "/tests/sgad_test_hostile";
constexpr const char* kRawUrl = "udpm://239.255.76.67:7667?ttl=0";

/// The integer after `label` in `text` (e.g. "12 messages rejected" with label
/// " messages rejected" read backwards); -1 if absent.
int64_t NumberBefore(const std::string& text, const std::string& label) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("([0-9]+)" + label))) return -1;
  return std::stoll(m[1].str());
}

}  // namespace

TEST_CASE("hostile packets to every process are counted and survived", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_hostile");
  const std::string dir = "/tmp/sgad_hostile_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string url = std::string("lcm.url=") + kRawUrl;
  {
    NetLab lab;
    lab.AddHost("host");
    LabProcess& policy = lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", url});
    LabProcess& logger = lab.Spawn("host", {kBinDir + "sgad-logger", "--out", dir + "/log.hdf5", "--set", url});
    LabProcess& sim = lab.Spawn("host", {kBinDir + "sgad-sim", "--client", "a", "--set", url, "--set", "episodes=0"});
    REQUIRE(logger.WaitForOutput("recording", std::chrono::seconds(20)));
    LabProcess& hostile =
        lab.Spawn("host", {kHostile, "--url", kRawUrl, "--client", "a", "--rounds", "20", "--rate", "400"});
    std::string out;
    const int rc = lab.Run("host",
                           {kBinDir + "sgad-rollout", "--set", url, "--set", "spawn=false", "--set", "clients=[a]",
                            "--episodes", "3", "--horizon", "4", "--json", "--out-dir", dir, "--set",
                            "sim_overrides=[task_config.horizon=400]"},
                           &out);
    CHECK(hostile.Wait(std::chrono::seconds(60)) == 0);
    const std::string report = hostile.Output();
    INFO("rollout:\n" << out << "\nhostile:\n" << report);
    CHECK(rc == 0);
    const std::vector<std::string> results = LinesStartingWith(out, "{\"task\":");
    REQUIRE(results.size() == 1);
    CHECK(IntField(results[0], "episodes") == 3);
    // The rollout refused every hostile episode event, config and status it saw (each of
    // them, or a later one it was subscribed to during the run). Its episodes are long
    // enough (about a second in all) to overlap the part of a hostile round (0.44 s) that
    // goes to those channels: with 40-step episodes the whole run (0.1 s) could fall
    // between them.
    CHECK(NumberBefore(out, " messages rejected on its subscriptions") > 0);

    // The policy: every hostile observation counted as malformed, no internal error.
    const std::vector<std::string> lines = LinesStartingWith(report, "{\"sent\":");
    REQUIRE(lines.size() == 1);
    CHECK(IntField(lines[0], "malformed") >= 8);
    CHECK(IntField(lines[0], "errors") == 0);
    CHECK(policy.running());

    // The simulator: still in command mode after hostile SHUTDOWNs; stopping it prints its
    // episodes, each with the messages it refused.
    REQUIRE(sim.running());
    sim.Signal(SIGTERM);
    CHECK(sim.Wait(std::chrono::seconds(20)) == 0);
    const std::vector<std::string> episodes = LinesStartingWith(sim.Output(), "{\"client\":\"a\"");
    CHECK(episodes.size() == 3);
    for (const std::string& e : episodes) CHECK(IntField(e, "rejected_messages") > 0);

    // The logger: every sweep episode written, the obs_dim-0 episode refused, every
    // hostile packet counted; a clean exit.
    REQUIRE(logger.running());
    logger.Signal(SIGINT);
    CHECK(logger.Wait(std::chrono::seconds(30)) == 0);
    INFO("logger:\n" << logger.Output());
    CHECK(NumberBefore(logger.Output(), " episodes in ") == 3);
    CHECK(NumberBefore(logger.Output(), " messages rejected") > 0);
    CHECK(NumberBefore(logger.Output(), " not recorded") == 1);
    CHECK(logger.Output().find("observation at step 3 has 0 entries") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
