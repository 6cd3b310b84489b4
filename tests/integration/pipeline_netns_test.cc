// The policy service and simulator processes over udpm in a private network namespace.

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>

#include "common/robomimic/robomimic.h"
#include "sgad/action_chunk_t.hpp"
#include "tests/support/netns_lab.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

constexpr const char* kUrl = kSetUrlTtl0;

std::string WriteCheckpoint() { return WriteTinyCheckpoint("sgad_pipeline"); }

/// The chunks of an LCM log file: obs_seq -> actions, for client `client`.
std::map<int64_t, std::vector<std::vector<double>>> ChunksOf(const std::string& path,
                                                             const std::string& client) {
  std::map<int64_t, std::vector<std::vector<double>>> out;
  lcm::LogFile log(path, "r");
  REQUIRE(log.good());
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    if (e->channel != "SGAD_ACT_" + client) continue;
    action_chunk_t m;
    REQUIRE(m.decode(e->data, 0, e->datalen) == e->datalen);
    out[m.obs_seq] = m.actions;
  }
  return out;
}

int CountLines(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

}  // namespace

TEST_CASE("policy and simulator processes run lockstep episodes over udpm", "[netns]") {
  // Both receive modes (lcm.receive: LCM's receive thread, and the handling thread reading
  // the socket itself), each with both send modes (lcm.send: LCM's sendmsg per message,
  // and the service's chunks of a batch in one sendmmsg).
  const std::string receive = GENERATE(std::string("lcm"), std::string("direct"));
  const std::string send = GENERATE(std::string("lcm"), std::string("direct"));
  INFO("lcm.receive " << receive << ", lcm.send " << send);
  const std::string ckpt = WriteCheckpoint();
  NetLab lab;
  lab.AddHost("host");
  lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl, "--set",
                     "lcm.receive=" + receive, "--set", "lcm.send=" + send});
  std::string out;
  const int rc = lab.Run("host", {kBinDir + "sgad-sim", "--set", kUrl, "--set", "lcm.receive=" + receive,
                                  "--set", "lcm.send=" + send, "--set", "episodes=3", "--set",
                                  "task_config.horizon=20", "--set", "seed=11"},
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
  const std::vector<std::string> policy = {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl};
  LabProcess& first = lab.Spawn("host", policy);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Realtime at 10 Hz: 60 steps take 6 s; the policy is down from 2 s to 4.5 s, longer
  // than one chunk lasts (15 steps).
  LabProcess& sim = lab.Spawn("host", {kBinDir + "sgad-sim", "--set", kUrl, "--set", "clock=realtime",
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

TEST_CASE("the logger records exactly the episodes of a session, and an LCM log", "[netns]") {
  const std::string ckpt = WriteCheckpoint();
  const std::string h5 = "/tmp/sgad_pipeline_log_" + std::to_string(getpid()) + ".hdf5";
  const std::string lcmlog = "/tmp/sgad_pipeline_log_" + std::to_string(getpid()) + ".lcmlog";
  NetLab lab;
  lab.AddHost("host");
  LabProcess& logger = lab.Spawn("host", {kBinDir + "sgad-logger", "--set", kUrl, "--out", h5, "--lcm-log", lcmlog});
  REQUIRE(logger.WaitForOutput("sgad-logger: recording", std::chrono::seconds(10)));
  lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::string out;
  const int rc = lab.Run("host", {kBinDir + "sgad-sim", "--set", kUrl, "--set", "episodes=3",
                                  "--set", "task_config.horizon=25", "--set", "seed=5"},
                         &out);
  CHECK(rc == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  logger.Signal(SIGTERM);
  CHECK(logger.Wait(std::chrono::seconds(10)) == 0);
  INFO(out << logger.Output());
  {
    const RobomimicReader reader(h5);
    REQUIRE(reader.DemoNames().size() == 3);
    CHECK(reader.Total() == 75);
    for (const std::string& demo : reader.DemoNames()) {
      const RobomimicEpisode e = reader.ReadEpisode(demo);
      CHECK(e.NumSamples() == 25);
      CHECK(e.obs.at("keypoint").rows() == 25);
      CHECK(e.states.rows() == 25);
      CHECK(e.extras.at("chunks").at("actions").rows() == 4);  // steps 0, 8, 16, 24
      CHECK(AttributeText(e.attributes.at("sampler")) == "random");
    }
    CHECK(reader.ReadEpisode("demo_2").attributes.at("seed") == AttributeValue(int64_t{7}));
    CHECK(reader.DataAttribute("config:sgad-sim:sim0").find("push_t") != std::string::npos);
  }
  std::ifstream log(lcmlog, std::ios::binary | std::ios::ate);
  CHECK(log.tellg() > 10000);
  std::remove(ckpt.c_str());
  std::remove(h5.c_str());
  std::remove(lcmlog.c_str());
}

TEST_CASE("a logger killed with SIGKILL keeps every episode it finished", "[netns]") {
  const std::string ckpt = WriteCheckpoint();
  const std::string h5 = "/tmp/sgad_pipeline_crash_" + std::to_string(getpid()) + ".hdf5";
  NetLab lab;
  lab.AddHost("host");
  LabProcess& logger = lab.Spawn("host", {kBinDir + "sgad-logger", "--set", kUrl, "--out", h5});
  REQUIRE(logger.WaitForOutput("sgad-logger: recording", std::chrono::seconds(10)));
  lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Realtime at 4x: 20 steps of 25 ms, half a second per episode.
  LabProcess& sim = lab.Spawn("host", {kBinDir + "sgad-sim", "--set", kUrl, "--set", "episodes=8",
                                       "--set", "clock=realtime", "--set", "realtime_factor=4",
                                       "--set", "task_config.horizon=20"});
  std::this_thread::sleep_for(std::chrono::milliseconds(2300));
  logger.Signal(SIGKILL);
  CHECK(logger.Wait(std::chrono::seconds(5)) == 128 + SIGKILL);
  CHECK(sim.Wait(std::chrono::seconds(30)) == 0);
  INFO(logger.Output());
  const RobomimicReader reader(h5);
  const std::vector<std::string> demos = reader.DemoNames();
  CHECK(demos.size() >= 2);
  CHECK(demos.size() < 8);
  for (const std::string& demo : demos) {
    const RobomimicEpisode e = reader.ReadEpisode(demo);
    CHECK(e.NumSamples() == 20);
    CHECK(e.actions.allFinite());
  }
  std::remove(ckpt.c_str());
  std::remove(h5.c_str());
}

TEST_CASE("observations replayed at full speed with the replay config give the same chunks",
          "[netns]") {
  const std::string ckpt = WriteCheckpoint();
  const std::string session = "/tmp/sgad_replay_session_" + std::to_string(getpid()) + ".lcmlog";
  const std::string replay = "/tmp/sgad_replay_chunks_" + std::to_string(getpid()) + ".lcmlog";
  // lcm-logger 1.3.1 rejects its documented short option -l: use --lcm-url.
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  const std::vector<std::string> policy = {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl,
                                           "--config", std::string(SGAD_SOURCE_DIR) + "/configs/service/replay.yaml",
                                           "--set", "server.sampler.name=selfgad"};
  {
    NetLab lab;
    lab.AddHost("host");
    LabProcess& recorder = lab.Spawn("host", {"lcm-logger", "-f", "--lcm-url=" + url, session});
    LabProcess& service = lab.Spawn("host", policy);
    // Both listening before the first observation (a loaded machine starts them slowly).
    REQUIRE(service.WaitForOutput("serving", std::chrono::seconds(30)));
    REQUIRE(recorder.WaitForOutput("Opening log file", std::chrono::seconds(30)));
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    // Realtime at 4x (25 ms per step) keeps the traffic paced as a real session is: a
    // lockstep flood of thousands of messages per second can overflow lcm-logger's queue.
    CHECK(lab.Run("host", {kBinDir + "sgad-sim", "--set", kUrl, "--set", "episodes=2",
                           "--set", "clock=realtime", "--set", "realtime_factor=4",
                           "--set", "task_config.horizon=30"}) == 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    recorder.Signal(SIGINT);
    recorder.Wait(std::chrono::seconds(5));
  }
  {
    NetLab lab;
    lab.AddHost("host");
    LabProcess& recorder = lab.Spawn("host", {"lcm-logger", "-f", "--lcm-url=" + url, "--channel=SGAD_ACT_.*", replay});
    LabProcess& service = lab.Spawn("host", policy);
    REQUIRE(service.WaitForOutput("serving", std::chrono::seconds(30)));
    REQUIRE(recorder.WaitForOutput("Opening log file", std::chrono::seconds(30)));
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    // At full speed (100x: the recording's observations back-to-back), as documented.
    CHECK(lab.Run("host", {"lcm-logplayer", "--speed=100", "--regexp=SGAD_OBS_.*",
                           "--lcm-url=" + url, session}) == 0);
    // Every chunk answered and logged: the replay sends 8 decisions' observations.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    recorder.Signal(SIGINT);
    recorder.Wait(std::chrono::seconds(5));
  }
  const auto original = ChunksOf(session, "sim0");
  const auto replayed = ChunksOf(replay, "sim0");
  CHECK(original.size() == 8);  // 2 episodes x steps 0, 8, 16, 24
  std::string seqs;
  for (const auto& [seq, a] : original) seqs += " o" + std::to_string(seq);
  for (const auto& [seq, a] : replayed) seqs += " r" + std::to_string(seq);
  INFO("obs_seq of the chunks:" << seqs);
  CHECK(replayed.size() == original.size());
  CHECK(replayed == original);
  std::remove(ckpt.c_str());
  std::remove(session.c_str());
  std::remove(replay.c_str());
}

}  // namespace sgad::testing
