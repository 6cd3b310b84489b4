// Authenticated messages on a LAN: the policy, a simulator in command mode and the
// rollout runner on three hosts of a LAN with configs/lcm/lan.yaml and a deployment key,
// and an attacker on a fourth host without the key. The attacker answers the simulator's
// observations with forged chunks (unsealed, and sealed with a wrong key), replays real
// chunks and commands, sends a rogue SHUTDOWN, a forged END event for every episode and
// observations of a client of its own. Every one of them is dropped and counted, and the
// lockstep sweep gives exactly the results of a sweep without the attacker.

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/support/netns_lab.h"
#include "tests/support/output_lines.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

const std::string kAttack = std::string(SGAD_BINARY_DIR) + "/tests/sgad_test_attack";
const std::string kLanConfig = std::string(SGAD_SOURCE_DIR) + "/configs/lcm/lan.yaml";
constexpr const char* kRawUrl = "udpm://239.255.76.67:7667?ttl=1";

/// Authentication counts of one process, from the transport's summary line at its exit.
struct Dropped {
  int missing = -1, bad_mac = -1, replayed = -1, too_old = -1, clock_skew = -1;
};

Dropped DroppedIn(const std::string& output) {
  static const std::regex line(
      R"(dropped (\d+) unauthenticated messages in all \(missing (\d+), bad_mac (\d+), replayed (\d+), )"
      R"(too_old (\d+), clock_skew (\d+)\))");
  std::smatch m;
  Dropped d;
  if (std::regex_search(output, m, line)) {
    d.missing = std::stoi(m[2]);
    d.bad_mac = std::stoi(m[3]);
    d.replayed = std::stoi(m[4]);
    d.too_old = std::stoi(m[5]);
    d.clock_skew = std::stoi(m[6]);
  }
  return d;
}

std::vector<std::string> ResultLines(const std::string& output) {
  std::vector<std::string> lines = LinesStartingWith(output, "{\"task\":");
  for (std::string& line : lines) line = WithoutField(WithoutField(line, "wall_s"), "record");
  return lines;
}

std::string MakeKey(const std::string& name) {
  const std::string path = "/tmp/sgad_auth_" + name + "_" + std::to_string(getpid()) + ".key";
  std::remove(path.c_str());
  std::string out;
  REQUIRE(RunCommand({kBinDir + "sgad-keygen", "--out", path}, &out) == 0);
  return path;
}

}  // namespace

TEST_CASE("with a key, forged and replayed chunks, a rogue SHUTDOWN and forged END events are dropped",
          "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_auth");
  const std::string key = MakeKey("deploy"), wrong = MakeKey("wrong");
  const std::string dir = "/tmp/sgad_auth_out_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  NetLab lab;
  for (const char* host : {"server", "robot", "runner", "attacker"}) lab.AddHost(host);
  lab.ConnectLan({"server", "robot", "runner", "attacker"});
  const std::vector<std::string> keyed = {"--config", kLanConfig, "--set", "lcm.key_file=" + key};
  const auto with = [&](std::vector<std::string> argv) {
    argv.insert(argv.begin() + 1, keyed.begin(), keyed.end());
    return argv;
  };
  LabProcess& policy = lab.Spawn("server", with({kBinDir + "sgad-policy", "--checkpoint", ckpt}));
  LabProcess& sim = lab.Spawn("robot", with({kBinDir + "sgad-sim", "--client", "a", "--set", "episodes=0"}));
  const auto sweep = [&](const std::string& name, std::string* out) {
    return lab.Run("runner",
                   with({kBinDir + "sgad-rollout", "--set", "spawn=false", "--set", "clients=[a]", "--episodes",
                         "4", "--horizon", "4", "--json", "--out-dir", dir + "/" + name, "--set",
                         "sim_overrides=[task_config.horizon=40]"}),
                   out);
  };
  std::string quiet;
  REQUIRE(sweep("quiet", &quiet) == 0);

  LabProcess& attacker = lab.Spawn("attacker", {kAttack, "--url", kRawUrl, "--victim", "a", "--wrong-key", wrong,
                                                "--seconds", "4", "--max-each", "15"});
  std::string attacked;
  const int rc = sweep("attacked", &attacked);
  CHECK(attacker.Wait(std::chrono::seconds(30)) == 0);
  const std::string report = attacker.Output();
  CHECK(sim.Wait(std::chrono::milliseconds(0)) == -1);  // the rogue SHUTDOWN did not stop it
  sim.Signal(SIGTERM);
  CHECK(sim.Wait(std::chrono::seconds(10)) == 0);
  policy.Signal(SIGTERM);
  CHECK(policy.Wait(std::chrono::seconds(10)) == 0);
  INFO("quiet sweep:\n" << quiet << "\nattacked sweep:\n" << attacked << "\nattacker:\n" << report
                        << "\nsim:\n" << sim.Output() << "\npolicy:\n" << policy.Output());
  REQUIRE(rc == 0);

  // The same episodes, bit for bit, with and without the attack.
  const std::vector<std::string> a = ResultLines(quiet), b = ResultLines(attacked);
  REQUIRE(a.size() == 1);
  CHECK(a == b);
  CHECK(a[0].find("\"episodes\":4,") != std::string::npos);

  const std::string json = LinesStartingWith(report, "{").at(0);
  const int forged = IntField(json, "forged_chunks"), wrong_mac = IntField(json, "wrong_mac_chunks");
  const int replayed_chunks = IntField(json, "replayed_chunks"), replayed_commands = IntField(json, "replayed_commands");
  CHECK(forged > 0);
  CHECK(wrong_mac == forged);
  CHECK(replayed_chunks > 0);
  CHECK(replayed_commands > 0);
  CHECK(IntField(json, "shutdowns") == 1);
  CHECK(IntField(json, "forged_ends") > 0);
  CHECK(IntField(json, "forged_observations") > 0);

  // The simulator dropped every forged or replayed chunk and command, and counted it.
  const Dropped s = DroppedIn(sim.Output());
  CHECK(s.missing == forged + 1);  // + the rogue SHUTDOWN
  CHECK(s.bad_mac == wrong_mac);
  CHECK(s.replayed == replayed_chunks + replayed_commands);
  CHECK(s.too_old == 0);
  CHECK(s.clock_skew == 0);
  CHECK(sim.Output().find("lcm auth: dropped a message on 'SGAD_SIM_CMD'") != std::string::npos);
  // The rollout dropped the forged END events (and the chunks it overhears).
  const Dropped r = DroppedIn(attacked);
  CHECK(r.missing == forged + IntField(json, "forged_ends"));
  CHECK(r.bad_mac == wrong_mac);
  CHECK(r.replayed == replayed_chunks);
  CHECK(attacked.find("lcm auth: dropped a message on 'SGAD_EPISODE'") != std::string::npos);
  // The policy served no unauthenticated client, and its heartbeat says so.
  CHECK(IntField(json, "status_authenticated") == 1);
  CHECK(IntField(json, "status_auth_missing") == IntField(json, "forged_observations"));
  CHECK(IntField(json, "status_unknown_client") == 0);
  CHECK(IntField(json, "status_malformed") == 0);
  const Dropped p = DroppedIn(policy.Output());
  CHECK(p.missing == IntField(json, "forged_observations"));

  std::filesystem::remove_all(dir);
  for (const std::string& f : {ckpt, key, wrong}) std::remove(f.c_str());
}

TEST_CASE("a process refuses a world-readable key file and a missing one, naming it", "[netns]") {
  const std::string key = MakeKey("mode");
  REQUIRE(chmod(key.c_str(), 0644) == 0);
  NetLab lab;
  lab.AddHost("host");
  std::string out;
  CHECK(lab.Run("host", {kBinDir + "sgad-sim", "--config", kLanConfig, "--set", "lcm.key_file=" + key, "--set",
                         "episodes=1"},
                &out) != 0);
  CHECK(out.find(key) != std::string::npos);
  CHECK(out.find("chmod 600") != std::string::npos);
  out.clear();
  // configs/lcm/lan.yaml names the deployment's key file; without it nothing starts.
  CHECK(lab.Run("host", {kBinDir + "sgad-sim", "--config", kLanConfig, "--set",
                         "lcm.key_file=/nonexistent/sgad.key", "--set", "episodes=1"},
                &out) != 0);
  CHECK(out.find("/nonexistent/sgad.key") != std::string::npos);
  std::remove(key.c_str());
}

}  // namespace sgad::testing
