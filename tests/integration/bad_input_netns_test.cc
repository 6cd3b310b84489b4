// Bad input over udpm: a separate publisher floods a simulator's observation channel
// with undecodable bytes, wrong sizes, NaN/inf, stale and out-of-order observations, a
// client id that does not match the channel, and an unknown client. The service keeps
// serving the well-behaved simulator, and its heartbeat counts exactly what was sent.

#include <unistd.h>

#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/support/netns_lab.h"
#include "tests/support/output_lines.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

const std::string kFlood = std::string(SGAD_BINARY_DIR) + "/tests/sgad_test_flood";
constexpr const char* kRawUrl = "udpm://239.255.76.67:7667?ttl=0";

}  // namespace

TEST_CASE("a flood of bad observations is counted and survived", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_flood");
  const std::string url = std::string("lcm.url=") + kRawUrl;
  NetLab lab;
  lab.AddHost("host");
  lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", url, "--set",
                     "server.clients=[sim0]", "--set", "server.max_obs_age_s=30"});
  LabProcess& sim = lab.Spawn("host", {kBinDir + "sgad-sim", "--set", url, "--set", "episodes=4", "--set",
                                       "task_config.horizon=60", "--set", "action_horizon=2", "--set",
                                       "seed=3"});
  std::string flood;
  const int rc = lab.Run("host",
                         {kFlood, "--url", kRawUrl, "--victim", "sim0", "--garbage", "150", "--wrong-size",
                          "60", "--nan", "60", "--mismatch", "30", "--unknown", "40", "--stale", "25",
                          "--out-of-order", "35", "--rate", "300"},
                         &flood);
  CHECK(sim.Wait(std::chrono::seconds(60)) == 0);
  INFO(flood << sim.Output());
  REQUIRE(rc == 0);
  CHECK(IntField(flood, "sent") == 400);
  CHECK(IntField(flood, "malformed") == 150 + 60 + 60 + 30);
  CHECK(IntField(flood, "unknown_client") == 40);
  CHECK(IntField(flood, "stale") == 25);
  CHECK(IntField(flood, "out_of_order") == 35);
  CHECK(IntField(flood, "errors") == 0);
  // The simulator's episodes all completed, every decision answered in time.
  int episodes = 0;
  for (const std::string& line : LinesStartingWith(sim.Output(), "{\"client\":\"sim0\"")) {
    ++episodes;
    CHECK(IntField(line, "steps") == 60);
    CHECK(IntField(line, "held_steps") == 0);
    CHECK(IntField(line, "chunks") == 30);
  }
  CHECK(episodes == 4);
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
