// The three processes on a LAN: three hosts (network namespaces) joined by a bridge,
// udpm with ttl=1, the policy on one host, a simulator on each of the others and the
// logger beside the second simulator.

#include <signal.h>
#include <unistd.h>

#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"
#include "tests/support/netns_lab.h"
#include "tests/support/output_lines.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

constexpr const char* kUrl = kSetUrlTtl1;

/// The sgad-sim JSON lines of `output` (one per episode).
std::vector<std::string> EpisodeLines(const std::string& output) {
  return LinesStartingWith(output, "{\"client\":");
}

}  // namespace

TEST_CASE("policy, two simulators and the logger on three hosts of a LAN", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_lan");
  const std::string h5 = "/tmp/sgad_lan_" + std::to_string(getpid()) + ".hdf5";
  NetLab lab;
  for (const char* host : {"server", "robot1", "robot2"}) lab.AddHost(host);
  lab.ConnectLan({"server", "robot1", "robot2"});
  LabProcess& logger = lab.Spawn("robot2", {kBinDir + "sgad-logger", "--set", kUrl, "--out", h5});
  // The logger prints this once it has subscribed; episodes must not start before.
  REQUIRE(logger.WaitForOutput("sgad-logger: recording", std::chrono::seconds(10)));
  lab.Spawn("server", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl});
  const auto sim = [&](const std::string& id, int seed) {
    return std::vector<std::string>{kBinDir + "sgad-sim", "--client", id, "--set", kUrl, "--set", "episodes=3",
                                    "--set", "task_config.horizon=30", "--set", "action_horizon=4",
                                    "--set", "seed=" + std::to_string(seed)};
  };
  LabProcess& first = lab.Spawn("robot1", sim("arm1", 10));
  LabProcess& second = lab.Spawn("robot2", sim("arm2", 20));
  CHECK(first.Wait(std::chrono::seconds(60)) == 0);
  CHECK(second.Wait(std::chrono::seconds(60)) == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  logger.Signal(SIGTERM);
  CHECK(logger.Wait(std::chrono::seconds(10)) == 0);
  INFO(first.Output() << second.Output() << logger.Output());

  for (LabProcess* p : {&first, &second}) {
    const std::vector<std::string> episodes = EpisodeLines(p->Output());
    REQUIRE(episodes.size() == 3);
    for (const std::string& e : episodes) {
      CHECK(IntField(e, "steps") == 30);
      CHECK(IntField(e, "held_steps") == 0);
      // Decisions at steps 0, 4, ..., 28: every one answered, by a chunk for this client.
      CHECK(IntField(e, "chunks") == 8);
      CHECK(IntField(e, "bad_chunks") == 0);
    }
  }
  const RobomimicReader reader(h5);
  CHECK(reader.DemoNames().size() == 6);
  int arm1 = 0, arm2 = 0;
  for (const std::string& demo : reader.DemoNames()) {
    const RobomimicEpisode e = reader.ReadEpisode(demo);
    CHECK(e.NumSamples() == 30);
    CHECK(e.extras.at("chunks").at("actions").rows() == 8);
    arm1 += AttributeText(e.attributes.at("client_id")) == "arm1";
    arm2 += AttributeText(e.attributes.at("client_id")) == "arm2";
  }
  CHECK(arm1 == 3);
  CHECK(arm2 == 3);
  std::remove(h5.c_str());
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
