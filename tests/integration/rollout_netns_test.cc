// sgad-rollout over udpm in a private network namespace: sweeps over processes it starts
// itself, and over simulators and a policy that are already running.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "common/json/json.h"
#include "common/robomimic/robomimic.h"
#include "tests/support/netns_lab.h"
#include "tests/support/output_lines.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

constexpr const char* kUrl = kSetUrlTtl0;

/// The JSON result lines of sgad-rollout's output, without the wall time and recording
/// path (which differ between equal runs).
std::vector<std::string> ResultLines(const std::string& output) {
  std::vector<std::string> lines = LinesStartingWith(output, "{\"task\":");
  for (std::string& line : lines) line = WithoutField(WithoutField(line, "wall_s"), "record");
  return lines;
}

std::string TempDir(const std::string& name) {
  const std::string dir = "/tmp/sgad_rollout_" + name + "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

/// One test's lab: a network namespace with host "host", a tiny checkpoint and a scratch
/// directory (TempDir), both removed when the scene ends. Not thread-safe.
struct RolloutScene {
  /// Writes the checkpoint and clears the directory, both named after `name`.
  explicit RolloutScene(const std::string& name)
      : ckpt(WriteTinyCheckpoint("sgad_rollout_" + name)), dir(TempDir(name)) {
    lab.AddHost("host");
  }
  ~RolloutScene() {
    std::filesystem::remove_all(dir);
    std::remove(ckpt.c_str());
  }
  RolloutScene(const RolloutScene&) = delete;
  RolloutScene& operator=(const RolloutScene&) = delete;

  /// Runs sgad-rollout with `args` on the host, its output into `out`; returns its exit code.
  int Rollout(const std::vector<std::string>& args, std::string* out) {
    std::vector<std::string> argv = {kBinDir + "sgad-rollout"};
    argv.insert(argv.end(), args.begin(), args.end());
    return lab.Run("host", argv, out);
  }
  /// Starts sgad-policy serving the checkpoint on the host.
  void SpawnPolicy() { lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kUrl}); }

  const std::string ckpt;  ///< the checkpoint file
  const std::string dir;   ///< the scratch directory
  NetLab lab;              ///< the namespace lab
};

}  // namespace

TEST_CASE("a sweep over spawned processes reproduces with any number of simulators", "[netns]") {
  RolloutScene scene("two");
  const std::vector<std::string> sweep = {
      "--checkpoint", scene.ckpt, "--sampler", "random", "--sampler",
      "selfgad:beta=10", "--horizon", "4", "--episodes", "4", "--json", "--set", kUrl,
      "--set", "sim_overrides=[task_config.horizon=25]"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = sweep;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  const std::string& two = scene.dir;
  const std::string one = TempDir("one");
  std::string out_two, out_one;
  REQUIRE(scene.Rollout(with({"--sims", "2", "--out-dir", two, "--set", "record=true"}), &out_two) == 0);
  REQUIRE(scene.Rollout(with({"--sims", "1", "--out-dir", one}), &out_one) == 0);
  INFO(out_two << out_one);
  const std::vector<std::string> a = ResultLines(out_two), b = ResultLines(out_one);
  REQUIRE(a.size() == 2);
  CHECK(a == b);  // lockstep: the same seeds give the same episodes on 2 sims as on 1
  CHECK(a[0].find("\"sampler\":\"random\",\"samples\":1,\"beta\":0,\"horizon\":4,\"drift\":0,"
                  "\"episodes\":4,") != std::string::npos);
  CHECK(a[1].find("\"sampler\":\"selfgad\",\"samples\":1,\"beta\":10,") != std::string::npos);
  CHECK(a[0].find("\"held_steps\":0") != std::string::npos);
  // The table, the per-episode log and one recording per configuration.
  CHECK(out_two.find("score (95% CI)") != std::string::npos);
  std::ifstream episodes(two + "/episodes.jsonl");
  int lines = 0;
  for (std::string line; std::getline(episodes, line);) lines += line.find("\"steps\":25") != std::string::npos;
  CHECK(lines == 8);
  for (const std::string label : {"random_n1_h4_d0", "selfgad_n1_b10_h4_d0"}) {
    const RobomimicReader reader(two + "/" + label + ".hdf5");
    CHECK(reader.DemoNames().size() == 4);
    CHECK(reader.Total() == 100);
  }
  std::filesystem::remove_all(one);
}

// One source of truth for h: the simulator's executed h travels with its observations,
// and every chunk the policy answers reports that h (not the checkpoint's training value).
TEST_CASE("a short recorded rollout at h=1 shows action_horizon 1 in every recorded chunk", "[netns]") {
  RolloutScene scene("h1");
  std::string out;
  const int rc = scene.Rollout({"--checkpoint", scene.ckpt, "--set", kUrl, "--sampler", "random",
                                "--horizon", "1", "--episodes", "2", "--sims", "1", "--json", "--out-dir",
                                scene.dir, "--set", "record=true", "--set",
                                "sim_overrides=[task_config.horizon=6]"},
                               &out);
  INFO(out);
  REQUIRE(rc == 0);
  const RobomimicReader reader(scene.dir + "/random_n1_h1_d0.hdf5");
  REQUIRE(reader.DemoNames().size() == 2);
  for (const std::string& demo : reader.DemoNames()) {
    INFO(demo);
    const RobomimicEpisode e = reader.ReadEpisode(demo);
    const RowMatrix& h = e.extras.at("chunks").at("action_horizon");
    CHECK(h.rows() == 6);  // h = 1: one chunk per step
    for (Eigen::Index i = 0; i < h.rows(); ++i) CHECK(h(i, 0) == 1.0);
  }
}

TEST_CASE("a sweep drives simulators and a policy that are already running", "[netns]") {
  RolloutScene scene("attach");
  scene.SpawnPolicy();
  NetLab& lab = scene.lab;
  LabProcess& sim_a = lab.Spawn("host", {kBinDir + "sgad-sim", "--client", "a", "--set", kUrl, "--set", "episodes=0"});
  lab.Spawn("host", {kBinDir + "sgad-sim", "--client", "b", "--set", kUrl, "--set", "episodes=0"});
  std::string out;
  const int rc = scene.Rollout({"--set", kUrl, "--set", "spawn=false", "--set", "clients=[a, b]",
                                "--episodes", "3", "--horizon", "5", "--json", "--out-dir", scene.dir,
                                "--set", "sim_overrides=[task_config.horizon=20]"},
                               &out);
  INFO(out);
  CHECK(rc == 0);
  const std::vector<std::string> lines = ResultLines(out);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("\"horizon\":5,\"drift\":0,\"episodes\":3,") != std::string::npos);
  CHECK(sim_a.running());  // addressed, not owned: the simulators keep running
}

TEST_CASE("an interrupted sweep stops the processes it started and keeps its episodes", "[netns]") {
  RolloutScene scene("interrupt");
  LabProcess& rollout = scene.lab.Spawn(
      "host", {kBinDir + "sgad-rollout", "--checkpoint", scene.ckpt, "--set", kUrl, "--episodes", "1000",
               "--sims", "2", "--horizon", "1", "--out-dir", scene.dir, "--set",
               "sim_overrides=[task_config.horizon=10]"});
  // Let some episodes finish first.
  for (int i = 0; i < 100 && rollout.Output().find("episode 10/") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  rollout.Signal(SIGINT);
  CHECK(rollout.Wait(std::chrono::seconds(20)) == 1);
  INFO(rollout.Output());
  CHECK(rollout.Output().find("sgad-rollout: interrupted") != std::string::npos);
  // No simulator or policy left behind: nothing runs in the host's namespace any more.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::string pids;
  for (const std::string& ns : scene.lab.Namespaces()) {
    std::FILE* p = ::popen(("ip netns pids " + ns).c_str(), "r");
    REQUIRE(p != nullptr);
    char buffer[256];
    while (std::fgets(buffer, sizeof(buffer), p) != nullptr) pids += buffer;
    ::pclose(p);
  }
  CHECK(pids.empty());
  std::ifstream episodes(scene.dir + "/episodes.jsonl");
  int lines = 0;
  for (std::string line; std::getline(episodes, line);) ++lines;
  CHECK(lines >= 10);
}

TEST_CASE("a sweep names a simulator that never answers", "[netns]") {
  RolloutScene scene("missing");
  scene.SpawnPolicy();
  std::string out;
  const int rc = scene.Rollout({"--set", kUrl, "--set", "spawn=false", "--set", "clients=[ghost]",
                                "--episodes", "1", "--out-dir", scene.dir, "--set", "episode_timeout_s=1.5"},
                               &out);
  INFO(out);
  CHECK(rc == 1);
  CHECK(out.find("simulator 'ghost' did not acknowledge its RESET") != std::string::npos);
}

/// The episode lines of `dir`/episodes.jsonl, sorted, without the client (which
/// simulator ran a seed depends on how the seeds were split).
std::vector<std::string> SortedEpisodes(const std::string& dir) {
  std::ifstream in(dir + "/episodes.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(WithoutField(line, "client"));
  std::sort(lines.begin(), lines.end());
  return lines;
}

TEST_CASE("a killed sweep resumes where it stopped and ends bit-identical to an uninterrupted one",
          "[netns]") {
  RolloutScene scene("resume");
  const std::vector<std::string> sweep = {
      "--checkpoint", scene.ckpt, "--sampler", "random", "--sampler", "selfgad", "--horizon", "4",
      "--sims", "2", "--json", "--set", kUrl, "--set", "sim_overrides=[task_config.horizon=25]"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = sweep;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  const std::string whole = TempDir("resume_whole");
  std::string out_whole, out_part, out_rest, out_again;
  REQUIRE(scene.Rollout(with({"--episodes", "6", "--out-dir", whole}), &out_whole) == 0);
  // The interrupted run: 3 of 6 episodes per configuration, then a line cut short by the kill.
  REQUIRE(scene.Rollout(with({"--episodes", "3", "--out-dir", scene.dir}), &out_part) == 0);
  REQUIRE(SortedEpisodes(scene.dir).size() == 6);
  { std::ofstream(scene.dir + "/episodes.jsonl", std::ios::app) << "{\"run\":\"random_n1_h4_d0\",\"conf"; }
  REQUIRE(scene.Rollout(with({"--episodes", "6", "--out-dir", scene.dir}), &out_rest) == 0);
  INFO(out_whole << out_rest);
  CHECK(out_rest.find("dropping a partial last line") != std::string::npos);
  CHECK(out_rest.find("random_n1_h4_d0: 3 of 6 episodes already in") != std::string::npos);
  const std::vector<std::string> a = SortedEpisodes(whole), b = SortedEpisodes(scene.dir);
  REQUIRE(a.size() == 12);
  CHECK(a == b);  // 6 kept + 6 new lines: nothing was run twice
  CHECK(ResultLines(out_whole) == ResultLines(out_rest));
  // Everything done: nothing runs, the same results, and the time the episodes took is
  // still in results.jsonl.
  REQUIRE(scene.Rollout(with({"--episodes", "6", "--out-dir", scene.dir}), &out_again) == 0);
  CHECK(ResultLines(out_again) == ResultLines(out_whole));
  {
    std::ifstream in(scene.dir + "/results.jsonl");
    int lines = 0;
    for (std::string line; std::getline(in, line); ++lines) {
      const Json j = Json::parse(line);
      INFO(line);
      CHECK(j.at("wall_s").get<double>() > 0.0);
    }
    CHECK(lines == 2);
  }
  CHECK(SortedEpisodes(scene.dir) == a);
  // resume=false starts afresh.
  REQUIRE(scene.Rollout(with({"--episodes", "2", "--out-dir", scene.dir, "--set", "resume=false"}),
                        &out_again) == 0);
  CHECK(SortedEpisodes(scene.dir).size() == 4);
  std::filesystem::remove_all(whole);
}

}  // namespace sgad::testing
