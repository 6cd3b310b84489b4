// Rollout sweeps as Slurm array jobs, in-process: the shard plan, the settings' checks,
// the batch scripts, the submission (against a stand-in sbatch on PATH that records its
// arguments) and the merge. The real cluster is tests/clients/rollout/slurm_cluster_test.sh.

#include "clients/rollout/slurm.h"

#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "common/json/json.h"
#include "service/samplers/sampler_settings.h"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A sweep of 2 configurations x 5 episodes in shards of 2 into a fresh folder `name`,
/// with a stand-in checkpoint file (only hashed, never loaded here).
RolloutConfig Sweep(const std::string& name) {
  const fs::path dir = testing::TestTempPath("sgad_slurm", name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path ckpt = dir / "model.h5";
  std::ofstream(ckpt) << "not a real checkpoint, only hashed";
  RolloutConfig c;
  c.checkpoint = ckpt.string();
  c.out_dir = (dir / "out").string();
  c.samplers.resize(2);
  c.samplers[1].name = "selfgad";
  c.samplers[1].settings<SelfGadSettings>().beta = 1000;
  c.action_horizons = {4};
  c.episodes = 5;
  c.slurm.shard_episodes = 2;
  return AbsoluteConfig(c);
}

EpisodeOutcome Outcome(int64_t seed) {
  EpisodeOutcome e;
  e.client_id = "rollout0";
  e.seed = seed;
  e.steps = 20;
  e.score = 0.1 * static_cast<double>(seed % 7) + 1.0 / 3.0;  // all 17 digits matter
  e.success = seed % 3 == 0;
  return e;
}

/// Logs the episodes of `shard` into its folder as its task would.
void RunShard(const SlurmShard& shard) {
  fs::create_directories(shard.dir);
  std::ofstream out(fs::path(shard.dir) / "episodes.jsonl", std::ios::app);
  for (int64_t s = shard.last_seed(); s >= shard.first_seed; --s) {  // any order
    out << EpisodeJson(Outcome(s), shard.run.label, shard.run.config_hash) << "\n";
  }
  std::ofstream(fs::path(shard.dir) / "results.jsonl")
      << "{\"run\":\"" << shard.run.label << "\",\"wall_s\":1.5}\n";
}

std::string ErrorOf(const RolloutConfig& c) {
  try {
    ValidateSlurm(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a sweep is cut into shards of consecutive seeds, configuration by configuration", "[slurm]") {
  const RolloutConfig c = Sweep("plan");
  const std::vector<SlurmShard> shards = PlanShards(c);
  REQUIRE(shards.size() == 6);
  CHECK(shards[0].Name() == "random_n1_h4_d0 seeds 100000-100001");
  CHECK(shards[2].Name() == "random_n1_h4_d0 seeds 100004-100004");
  CHECK(shards[2].episodes == 1);
  CHECK(shards[3].Name() == "selfgad_n1_b1000_h4_d0 seeds 100000-100001");
  CHECK(shards[5].index == 5);
  CHECK(shards[5].dir == c.out_dir + "/shards/selfgad_n1_b1000_h4_d0/seeds_100004-100004");
  CHECK(shards[5].log_path() == shards[5].dir + "/slurm.log");
  // The shard's own configuration hashes as the sweep's does.
  CHECK(shards[4].run.config_hash == PlanRuns(c)[1].config_hash);
}

TEST_CASE("Slurm settings are checked with errors that name the key", "[slurm]") {
  RolloutConfig c = Sweep("validate");
  CHECK(ErrorOf(c).empty());
  for (const char* t : {"30", "10:00", "02:00:00", "1-12", "1-12:30", "2-00:00:00", "UNLIMITED"}) {
    c.slurm.time = t;
    CHECK(ErrorOf(c).empty());
  }
  c.slurm.time = "2h";
  CHECK(ErrorOf(c).find("rollout.slurm.time: '2h' is not a Slurm time") != std::string::npos);
  c = Sweep("validate");
  c.slurm.extra = {"--mem=4G", "qos=short"};
  CHECK(ErrorOf(c).find("rollout.slurm.extra[1]: 'qos=short' is not an sbatch option") != std::string::npos);
  c.slurm.extra = {"--mem=4G\n#SBATCH --x"};
  CHECK(ErrorOf(c).find("rollout.slurm.extra[0]") != std::string::npos);
  c = Sweep("validate");
  c.slurm.partition = "gpu; rm";
  CHECK(ErrorOf(c).find("rollout.slurm.partition: 'gpu; rm' is not a partition name") != std::string::npos);
  c = Sweep("validate");
  c.slurm.merge_after = {"12x"};
  CHECK(ErrorOf(c).find("rollout.slurm.merge_after[0]: '12x' is not a Slurm job id") != std::string::npos);
  c = Sweep("validate");
  c.spawn = false;
  CHECK(ErrorOf(c).find("rollout.spawn: a Slurm sweep starts its own processes") != std::string::npos);
  // Bounds and unknown keys, as for every config key.
  CHECK_THROWS_WITH(LoadConfig<RolloutConfig>("", {"slurm.cpus_per_task=-1"}),
                    Catch::Contains("key 'slurm.cpus_per_task': value -1 is out of range [0, 4096]"));
  CHECK_THROWS_WITH(LoadConfig<RolloutConfig>("", {"slurm.shard_episodes=0"}),
                    Catch::Contains("key 'slurm.shard_episodes': value 0 is out of range"));
  CHECK_THROWS_WITH(LoadConfig<RolloutConfig>("", {"slurm.network=lan"}),
                    Catch::Contains("key 'slurm.network'"));
  CHECK_THROWS_WITH(LoadConfig<RolloutConfig>("", {"slurm.partiton=x"}),
                    Catch::Contains("key 'slurm.partiton': unknown key"));
}

TEST_CASE("the batch scripts carry the Slurm settings and one line per shard to run", "[slurm]") {
  RolloutConfig c = Sweep("scripts");
  c.slurm.partition = "short";
  c.slurm.account = "lab1";
  c.slurm.max_parallel = 2;
  c.slurm.extra = {"--mem=2G", "--qos=low"};
  c.slurm.then = {"echo merged"};
  const SlurmPlan plan = PlanSlurm(c);
  REQUIRE(plan.todo.size() == 6);
  const std::string& a = plan.array_script;
  CHECK(a.rfind("#!/bin/bash\n#SBATCH --job-name=sgad-rollout\n#SBATCH --array=0-5%2\n", 0) == 0);
  CHECK(a.find("#SBATCH --cpus-per-task=3\n") != std::string::npos);  // 2 sims + the policy
  CHECK(a.find("#SBATCH --time=02:00:00\n") != std::string::npos);
  CHECK(a.find("#SBATCH --partition=short\n#SBATCH --account=lab1\n") != std::string::npos);
  CHECK(a.find("#SBATCH --mem=2G\n#SBATCH --qos=low\n") != std::string::npos);
  CHECK(a.find("'" + c.out_dir + "/shards/random_n1_h4_d0/seeds_100000-100001'  # 0: random_n1_h4_d0 seeds") !=
        std::string::npos);
  CHECK(a.find("unshare -n") != std::string::npos);
  const std::string& m = plan.merge_script;
  CHECK(m.find("#SBATCH --kill-on-invalid-dep=yes\n") != std::string::npos);
  CHECK(m.find("#SBATCH --time=00:30:00\n") != std::string::npos);
  CHECK(m.find("--slurm-merge\necho merged\n") != std::string::npos);
  // Bash must accept the script.
  const fs::path script = fs::path(c.out_dir).parent_path() / "array.sh";
  std::ofstream(script) << a;
  CHECK(std::system(("bash -n " + script.string()).c_str()) == 0);
}

TEST_CASE("a submission skips complete shards and makes the merge wait for the array", "[slurm]") {
  RolloutConfig c = Sweep("submit");
  const std::vector<SlurmShard> shards = PlanShards(c);
  RunShard(shards[0]);
  RunShard(shards[4]);
  // The seeds of shard 1 half logged in the sweep's own file (an earlier local run).
  fs::create_directories(c.out_dir);
  std::ofstream(fs::path(c.out_dir) / "episodes.jsonl")
      << EpisodeJson(Outcome(100002), shards[1].run.label, shards[1].run.config_hash) << "\n";
  // Shard 1's own log ends in a line cut short by a killed task.
  fs::create_directories(shards[1].dir);
  std::ofstream(shards[1].dir + "/episodes.jsonl") << "{\"run\":\"random_n1_h4_d0\",\"conf";
  // A stand-in sbatch: records its arguments, answers job ids 41, 42, ...
  const fs::path bin = fs::path(c.out_dir).parent_path() / "bin";
  fs::create_directories(bin);
  const fs::path calls = bin / "calls.txt";
  std::ofstream(bin / "sbatch") << "#!/bin/sh\necho \"$@\" >>" << calls.string()
                                << "\necho $((41 + $(wc -l <" << calls.string() << ") - 1))\n";
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const std::string old_path = getenv("PATH");
  setenv("PATH", (bin.string() + ":" + old_path).c_str(), 1);
  const SlurmPlan plan = PlanSlurm(c);
  CHECK(plan.todo == std::vector<int>{1, 2, 3, 5});
  const SlurmSubmission sub = SubmitSlurm(c, plan);
  setenv("PATH", old_path.c_str(), 1);
  CHECK(sub.array_job == "41");
  CHECK(sub.merge_job == "42");
  CHECK(Read(calls) == "--parsable " + plan.array_path + "\n--parsable --dependency=afterok:41 " +
                           plan.merge_path + "\n");
  CHECK(Read(plan.array_path).find("#SBATCH --array=0-3\n") != std::string::npos);
  // Shard 1's config: one configuration on its own seeds, and the seed logged elsewhere
  // is in its log (after the cut line is dropped), so its task runs only the other one.
  const RolloutConfig s1 = LoadConfig<RolloutConfig>(shards[1].dir + "/shard.yaml");
  CHECK(s1.seed == 100002);
  CHECK(s1.episodes == 2);
  CHECK(s1.out_dir == shards[1].dir);
  REQUIRE(s1.samplers.size() == 1);
  CHECK(PlanRuns(s1)[0].config_hash == shards[1].run.config_hash);
  const std::vector<LoggedEpisode> pre = ReadEpisodeLog(shards[1].dir + "/episodes.jsonl");
  REQUIRE(pre.size() == 1);
  CHECK(pre[0].episode.seed == 100002);
  // The guided configuration's shard config reproduces its label and hash too.
  const RolloutConfig s5 = LoadConfig<RolloutConfig>(shards[5].dir + "/shard.yaml");
  CHECK(PlanRuns(s5)[0].label == "selfgad_n1_b1000_h4_d0");
  CHECK(PlanRuns(s5)[0].config_hash == shards[5].run.config_hash);
  CHECK(!fs::exists(shards[0].dir + "/shard.yaml"));  // complete: not submitted
}

TEST_CASE("the merge lays the shards out as a local run does and names missing shards", "[slurm]") {
  RolloutConfig c = Sweep("merge");
  const std::vector<SlurmShard> shards = PlanShards(c);
  fs::create_directories(c.out_dir);
  const std::string other_episode = EpisodeJson(Outcome(7), "other_run", "0123456789abcdef");
  std::ofstream(fs::path(c.out_dir) / "episodes.jsonl") << other_episode << "\n";
  std::ofstream(fs::path(c.out_dir) / "results.jsonl") << "{\"run\":\"other_run\",\"score\":0.5}\n";
  for (const SlurmShard& sh : shards) {
    if (sh.index != 4) RunShard(sh);
  }
  try {
    MergeShards(c);
    FAIL("merged with a shard missing");
  } catch (const RolloutError& e) {
    const std::string what = e.what();
    CHECK(what.find("1 of 6 shards have episodes missing") != std::string::npos);
    CHECK(what.find("shard 4 (selfgad_n1_b1000_h4_d0 seeds 100002-100003): 0 of 2 episodes logged, not started; "
                    "its log: " + shards[4].dir + "/slurm.log") != std::string::npos);
  }
  RunShard(shards[4]);
  const std::vector<RunSummary> runs = MergeShards(c);
  REQUIRE(runs.size() == 2);
  // episodes.jsonl: other runs' lines first, then each configuration in seed order.
  std::vector<std::string> lines;
  std::ifstream in(fs::path(c.out_dir) / "episodes.jsonl");
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  REQUIRE(lines.size() == 11);
  CHECK(lines[0] == other_episode);
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 5; ++j) {
      CHECK(lines[1 + 5 * r + j] == EpisodeJson(Outcome(100000 + j), shards[3 * r].run.label,
                                                shards[3 * r].run.config_hash));
    }
  }
  // results.jsonl: the other run's line kept, then the summaries a local run computes.
  std::vector<EpisodeOutcome> five;
  for (int j = 0; j < 5; ++j) five.push_back(Outcome(100000 + j));
  RunSummary expect = Summarize(c.task, shards[0].run.spec, five);
  expect.wall_s = 4.5;  // three shards of 1.5 s
  expect.config_hash = shards[0].run.config_hash;
  const std::string results = Read(fs::path(c.out_dir) / "results.jsonl");
  CHECK(results.rfind("{\"run\":\"other_run\",\"score\":0.5}\n" + expect.Json() + "\n", 0) == 0);
  CHECK(runs[0].score.mean == expect.score.mean);
  CHECK(runs[0].score.ci95 == expect.score.ci95);
  // Merging again changes nothing.
  const std::string episodes = Read(fs::path(c.out_dir) / "episodes.jsonl");
  MergeShards(c);
  CHECK(Read(fs::path(c.out_dir) / "episodes.jsonl") == episodes);
  CHECK(Read(fs::path(c.out_dir) / "results.jsonl") == results);
}

}  // namespace sgad
