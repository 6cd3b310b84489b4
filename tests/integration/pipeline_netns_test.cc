// The policy service and simulator processes over udpm in a private network namespace.

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#include <catch2/catch.hpp>

#include "service/checkpoint.h"
#include "service/learner.h"
#include "tests/support/netns_lab.h"

namespace sgad {
namespace {

using testing::LabProcess;
using testing::NetLab;

const std::string kBin = std::string(SGAD_BINARY_DIR) + "/bin/";
constexpr const char* kUrl = "lcm.url=udpm://239.255.76.67:7667?ttl=0";

/// An untrained PushT-sized policy (O=20, A=2): fast, and enough to exercise the pipeline.
std::string WriteCheckpoint() {
  Checkpoint ck;
  PolicyConfig& p = ck.config.policy;
  p.obs_dim = 20;
  p.action_dim = 2;
  p.network.hidden_dim = 32;
  p.network.num_blocks = 1;
  p.network.time_embed_dim = 8;
  p.scheduler.type = "ddim";
  p.scheduler.diffusion.ddim_steps = 10;
  ck.obs_normalizer = Normalizer(Eigen::VectorXd::Zero(20), Eigen::VectorXd::Constant(20, 512));
  ck.action_normalizer = Normalizer(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, 512));
  ck.params = MakeDenoiser<float>(p.network, ShapeOf(p), 1)->params();
  ck.ema = ck.params;
  const std::string path = "/tmp/sgad_pipeline_" + std::to_string(getpid()) + ".h5";
  SaveCheckpoint(path, ck);
  return path;
}

int CountLines(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

}  // namespace

TEST_CASE("policy and simulator processes run lockstep episodes over udpm", "[netns]") {
  const std::string ckpt = WriteCheckpoint();
  NetLab lab;
  lab.AddHost("host");
  lab.Spawn("host", {kBin + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl});
  std::string out;
  const int rc = lab.Run("host", {kBin + "sgad-sim", "--set", kUrl, "--set", "episodes=3",
                                  "--set", "task_config.horizon=20", "--set", "seed=11"},
                         &out);
  std::remove(ckpt.c_str());
  INFO(out);
  CHECK(rc == 0);
  CHECK(CountLines(out, "\"steps\":20") == 3);
  CHECK(CountLines(out, "\"seed\":11,") == 1);
  CHECK(CountLines(out, "\"seed\":13,") == 1);
}

TEST_CASE("a killed and restarted policy: the sim holds, then recovers", "[netns]") {
  const std::string ckpt = WriteCheckpoint();
  NetLab lab;
  lab.AddHost("host");
  const std::vector<std::string> policy = {kBin + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl};
  LabProcess& first = lab.Spawn("host", policy);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Realtime at 10 Hz: 60 steps take 6 s; the policy is down from 2 s to 4.5 s, longer
  // than one chunk lasts (15 steps).
  LabProcess& sim = lab.Spawn("host", {kBin + "sgad-sim", "--set", kUrl, "--set", "clock=realtime",
                                       "--set", "episodes=1", "--set", "task_config.horizon=60"});
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  first.Signal(SIGKILL);
  first.Wait(std::chrono::seconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  lab.Spawn("host", policy);
  const int rc = sim.Wait(std::chrono::seconds(30));
  std::remove(ckpt.c_str());
  const std::string out = sim.Output();
  INFO(out);
  CHECK(rc == 0);
  REQUIRE(CountLines(out, "\"steps\":60") == 1);
  // Some steps were held while the policy was away, and most were not.
  const size_t held = out.find("\"held_steps\":");
  REQUIRE(held != std::string::npos);
  const int held_steps = std::atoi(out.c_str() + held + 13);
  CHECK(held_steps > 3);
  CHECK(held_steps < 45);
}

}  // namespace sgad
