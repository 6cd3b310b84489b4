#include "clients/rollout/slurm.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/check/check.h"
#include "common/json/json.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ThisExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path().string() : exe.parent_path().string();
}

std::string Absolute(const std::string& path) {
  return path.empty() ? path : fs::absolute(path).lexically_normal().string();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw RolloutError("cannot write " + path.string());
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// `s` as one single-quoted shell word.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') {
      out += "'\\''";
    } else {
      out += ch;
    }
  }
  return out + "'";
}

/// The shards' folder of a sweep.
fs::path ShardsDir(const RolloutConfig& config) { return fs::path(config.out_dir) / "shards"; }
/// The submission's folder of a sweep.
fs::path SlurmDir(const RolloutConfig& config) { return fs::path(config.out_dir) / "slurm"; }

std::string RunKey(const std::string& label, const std::string& hash) { return label + "\n" + hash; }

/// Throws ConfigError for `key` unless `value` matches `pattern` (`what` says the form).
void RequireForm(const std::string& key, const std::string& value, const std::regex& pattern,
                 const std::string& what) {
  if (!std::regex_match(value, pattern)) {
    throw ConfigError(fmt::format("rollout.{}: '{}' is not {}", key, value, what));
  }
}

/// A command's exit code and its combined stdout and stderr.
struct CommandResult {
  int code = -1;
  std::string output;
};

/// Runs `argv` (argv[0] looked up in PATH) and collects its output. Throws RolloutError
/// if it cannot be started.
CommandResult RunCommand(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe(fds) != 0) throw RolloutError(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw RolloutError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  CommandResult r;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    r.output.append(buffer, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (r.code == 127 && r.output.find("cannot run ") == 0) {
    throw RolloutError(fmt::format("{}: is Slurm installed and on PATH? ({})", argv[0], r.output));
  }
  return r;
}

/// The job id `sbatch --parsable` printed ("id" or "id;cluster" on its last line).
std::string ParseJobId(const CommandResult& r, const std::string& what) {
  std::istringstream in(r.output);
  std::string last;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) last = line;
  }
  last = last.substr(0, last.find(';'));
  if (r.code != 0 || !std::regex_match(last, std::regex("[0-9]+"))) {
    throw RolloutError(fmt::format("sbatch could not submit {} (exit {}):\n{}", what, r.code, r.output));
  }
  return last;
}

/// The #SBATCH lines both jobs share: partition, account, extra options, folder.
std::string CommonHeader(const SlurmConfig& s) {
  std::string out;
  if (!s.partition.empty()) out += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.account.empty()) out += "#SBATCH --account=" + s.account + "\n";
  out += "#SBATCH --chdir=" + fs::current_path().string() + "\n";
  for (const std::string& e : s.extra) out += "#SBATCH " + e + "\n";
  return out;
}

std::string ArrayScript(const RolloutConfig& config, const std::vector<SlurmShard>& shards,
                        const std::vector<int>& todo) {
  const SlurmConfig& s = config.slurm;
  const int cpus = s.cpus_per_task > 0 ? s.cpus_per_task : config.sims + 1;
  std::string array = fmt::format("0-{}", todo.size() - 1);
  if (s.max_parallel > 0) array += fmt::format("%{}", s.max_parallel);
  std::string out = "#!/bin/bash\n";
  out += fmt::format("#SBATCH --job-name={}\n", s.job_name);
  out += fmt::format("#SBATCH --array={}\n", array);
  out += fmt::format("#SBATCH --time={}\n", s.time);
  out += fmt::format("#SBATCH --cpus-per-task={}\n", cpus);
  out += "#SBATCH --ntasks=1\n";
  out += fmt::format("#SBATCH --output={}/logs/%x_%A_%a.out\n", SlurmDir(config).string());
  out += CommonHeader(s);
  out += fmt::format(
      "# One shard of the rollout sweep {} per array task: a configuration on a range of\n"
      "# episode seeds, run by sgad-rollout with its own policy service and simulators in a\n"
      "# private network namespace, into the shard's folder. Generated by sgad-rollout --slurm.\n",
      config.out_dir);
  out += "set -uo pipefail\n";
  out += "rollout=" + Quote(config.bin_dir + "/sgad-rollout") + "\n";
  out += "network=" + s.network + "\n";
  out += fmt::format("delayed={}\n", config.network_delay_ms > 0 ? 1 : 0);
  out += "shards=(\n";
  for (size_t i = 0; i < todo.size(); ++i) {
    const SlurmShard& sh = shards[static_cast<size_t>(todo[i])];
    out += fmt::format("  {}  # {}: {}\n", Quote(sh.dir), i, sh.Name());
  }
  out += ")\n";
  out += R"SH(task=${SLURM_ARRAY_TASK_ID:?not an array task}
[ "$task" -lt "${#shards[@]}" ] || { echo "array task $task: this sweep has ${#shards[@]} shards" >&2; exit 2; }
dir=${shards[$task]}
mkdir -p "$dir"
exec >>"$dir/slurm.log" 2>&1
job="${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_$task"
echo "== job $job on $(hostname) at $(date -u +%FT%TZ)"
echo "running job $job on $(hostname) since $(date -u +%FT%TZ)" >"$dir/status"
url='udpm://239.255.76.67:7667?ttl=0'
sets=()
ns=()
if [ "$network" != host ] && unshare -n true 2>/dev/null; then
  ns=(unshare -n)
elif [ "$network" != host ] && unshare -rn true 2>/dev/null; then
  ns=(unshare -rn)
elif [ "$network" = netns ]; then
  echo "sgad-rollout shard: network=netns, but this node allows no private network namespace (unshare -n, unshare -rn)"
  echo "exit 3 job $job: no private network namespace allowed" >"$dir/status"
  exit 3
fi
if [ ${#ns[@]} -eq 0 ]; then
  # The node's own network: udpm ttl=0 stays on this host; a port of this job keeps
  # shards sharing the node apart.
  port=$((20000 + ${SLURM_JOB_ID:-0} % 40000))
  url="udpm://239.255.76.67:$port?ttl=0"
  # With an added network delay the simulators' group gets a port of this job too.
  [ "$delayed" -eq 1 ] && sets=(--set "sim_url=udpm://239.255.76.68:$((port + 1))?ttl=0")
  echo "sgad-rollout shard: no private network namespace here (network=$network); using the node's network, $url ${sets[*]}"
fi
sets+=(--set "lcm.url=$url")
term=0
trap 'term=1' TERM
if [ ${#ns[@]} -gt 0 ]; then
  "${ns[@]}" sh -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"' shard \
    "$rollout" --config "$dir/shard.yaml" "${sets[@]}"
else
  "$rollout" --config "$dir/shard.yaml" "${sets[@]}"
fi
rc=$?
how="exit $rc"
[ "$term" -eq 1 ] && how="$how after SIGTERM (time limit or scancel)"
echo "$how job $job on $(hostname) at $(date -u +%FT%TZ)" >"$dir/status"
echo "== $how"
exit $rc
)SH";
  return out;
}

std::string MergeScript(const RolloutConfig& config, const std::string& sweep_path) {
  const SlurmConfig& s = config.slurm;
  std::string out = "#!/bin/bash\n";
  out += fmt::format("#SBATCH --job-name={}-merge\n", s.job_name);
  out += fmt::format("#SBATCH --time={}\n", s.merge_time);
  out += "#SBATCH --cpus-per-task=1\n#SBATCH --ntasks=1\n";
  out += fmt::format("#SBATCH --output={}/merge.log\n#SBATCH --open-mode=append\n", SlurmDir(config).string());
  out += "#SBATCH --kill-on-invalid-dep=yes\n";
  out += CommonHeader(s);
  out += fmt::format(
      "# Merges the shards of the rollout sweep {} into its episodes.jsonl and results.jsonl,\n"
      "# as a local run lays them out. Generated by sgad-rollout --slurm.\n",
      config.out_dir);
  out += "set -euo pipefail\n";
  out += "echo \"== merge job ${SLURM_JOB_ID:-} on $(hostname) at $(date -u +%FT%TZ)\"\n";
  out += Quote(config.bin_dir + "/sgad-rollout") + " --config " + Quote(sweep_path) + " --slurm-merge\n";
  for (const std::string& line : s.then) out += line + "\n";
  return out;
}

/// A shard's status file, or a note that it has none.
std::string ShardStatus(const SlurmShard& shard) {
  std::string status = ReadFile(fs::path(shard.dir) / "status");
  while (!status.empty() && (status.back() == '\n' || status.back() == '\r')) status.pop_back();
  return status.empty() ? std::string("not started") : status;
}

/// "shard 3 (<name>): <n> of <m> episodes logged, <status>; its log: <path>" lines.
std::string DescribeIncomplete(const std::vector<SlurmShard>& shards, const LoggedEpisodes& logged,
                               int* count) {
  std::string out;
  *count = 0;
  for (const SlurmShard& sh : shards) {
    if (logged.Complete(sh)) continue;
    ++*count;
    out += fmt::format("\n  shard {} ({}): {} of {} episodes logged, {}; its log: {}", sh.index, sh.Name(),
                       logged.Of(sh).size(), sh.episodes, ShardStatus(sh), sh.log_path());
  }
  return out;
}

}  // namespace

std::string SlurmShard::Name() const { return fmt::format("{} seeds {}-{}", run.label, first_seed, last_seed()); }

RolloutConfig AbsoluteConfig(const RolloutConfig& config) {
  RolloutConfig c = config;
  c.checkpoint = Absolute(c.checkpoint);
  c.weak_checkpoint = Absolute(c.weak_checkpoint);
  c.policy_config = Absolute(c.policy_config);
  c.lcm.key_file = Absolute(c.lcm.key_file);
  c.out_dir = Absolute(c.out_dir);
  c.bin_dir = Absolute(c.bin_dir.empty() ? ThisExecutableDir() : c.bin_dir);
  return c;
}

void ValidateSlurm(const RolloutConfig& config) {
  const SlurmConfig& s = config.slurm;
  if (!config.spawn) {
    throw ConfigError("rollout.spawn: a Slurm sweep starts its own processes in every shard (spawn: true)");
  }
  const std::regex time(R"((\d+)|(\d+:\d{1,2})|(\d+:\d{1,2}:\d{1,2})|(\d+-\d+)|(\d+-\d+:\d{1,2})|(\d+-\d+:\d{1,2}:\d{1,2})|UNLIMITED|INFINITE)");
  const std::string forms = "a Slurm time (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)";
  RequireForm("slurm.time", s.time, time, forms);
  RequireForm("slurm.merge_time", s.merge_time, time, forms);
  const std::regex name(R"([A-Za-z0-9_.,+-]*)");
  RequireForm("slurm.partition", s.partition, name, "a partition name (letters, digits, _ . , + -)");
  RequireForm("slurm.account", s.account, name, "an account name (letters, digits, _ . , + -)");
  RequireForm("slurm.job_name", s.job_name, std::regex(R"([A-Za-z0-9_.+-]+)"),
              "a job name (letters, digits, _ . + -; not empty)");
  for (size_t i = 0; i < s.extra.size(); ++i) {
    RequireForm(fmt::format("slurm.extra[{}]", i), s.extra[i], std::regex(R"(-[^\x00-\x1f]*)"),
                "an sbatch option on one line, starting with '-' (e.g. --mem=4G)");
  }
  for (size_t i = 0; i < s.then.size(); ++i) {
    RequireForm(fmt::format("slurm.then[{}]", i), s.then[i], std::regex(R"([^\x00-\x08\x0a-\x1f]+)"),
                "a shell command on one line");
  }
  for (size_t i = 0; i < s.merge_after.size(); ++i) {
    RequireForm(fmt::format("slurm.merge_after[{}]", i), s.merge_after[i], std::regex(R"([0-9]+(_[0-9]+)?)"),
                "a Slurm job id (e.g. 1234 or 1234_5)");
  }
  if (config.out_dir.empty()) throw ConfigError("rollout.out_dir: a Slurm sweep needs an output folder");
}

std::vector<SlurmShard> PlanShards(const RolloutConfig& config) {
  std::vector<SlurmShard> shards;
  const int size = config.slurm.shard_episodes;
  for (const PlannedRun& run : PlanRuns(config)) {
    for (int first = 0; first < config.episodes; first += size) {
      SlurmShard sh;
      sh.index = static_cast<int>(shards.size());
      sh.run = run;
      sh.first_episode = first;
      sh.episodes = std::min(size, config.episodes - first);
      sh.first_seed = config.seed + first;
      sh.dir = (ShardsDir(config) / run.label / fmt::format("seeds_{}-{}", sh.first_seed, sh.last_seed())).string();
      shards.push_back(std::move(sh));
    }
  }
  return shards;
}

LoggedEpisodes::LoggedEpisodes(const std::string& out_dir) {
  std::vector<fs::path> files = {fs::path(out_dir) / "episodes.jsonl"};
  std::vector<fs::path> shard_files;
  std::error_code ec;
  const fs::path shards = fs::path(out_dir) / "shards";
  if (fs::is_directory(shards, ec)) {
    for (const fs::directory_entry& run : fs::directory_iterator(shards)) {
      if (!run.is_directory()) continue;
      for (const fs::directory_entry& range : fs::directory_iterator(run.path())) {
        const fs::path f = range.path() / "episodes.jsonl";
        if (range.is_directory() && fs::exists(f)) shard_files.push_back(f);
      }
    }
  }
  std::sort(shard_files.begin(), shard_files.end());
  files.insert(files.end(), shard_files.begin(), shard_files.end());
  for (const fs::path& f : files) {
    for (LoggedEpisode& e : ReadEpisodeLog(f.string())) {
      by_run_[RunKey(e.run, e.config_hash)].emplace(e.episode.seed, e);
    }
  }
}

const LoggedEpisode* LoggedEpisodes::Find(const PlannedRun& run, int64_t seed) const {
  const auto r = by_run_.find(RunKey(run.label, run.config_hash));
  if (r == by_run_.end()) return nullptr;
  const auto e = r->second.find(seed);
  return e == r->second.end() ? nullptr : &e->second;
}

std::vector<LoggedEpisode> LoggedEpisodes::Of(const SlurmShard& shard) const {
  std::vector<LoggedEpisode> out;
  for (int64_t seed = shard.first_seed; seed <= shard.last_seed(); ++seed) {
    if (const LoggedEpisode* e = Find(shard.run, seed)) out.push_back(*e);
  }
  return out;
}

bool LoggedEpisodes::Complete(const SlurmShard& shard) const {
  return static_cast<int>(Of(shard).size()) == shard.episodes;
}

SlurmPlan PlanSlurm(const RolloutConfig& config) {
  ValidateSlurm(config);
  SlurmPlan plan;
  plan.shards = PlanShards(config);
  if (config.resume) {
    const LoggedEpisodes logged(config.out_dir);
    for (const SlurmShard& sh : plan.shards) {
      if (!logged.Complete(sh)) plan.todo.push_back(sh.index);
    }
  } else {
    for (const SlurmShard& sh : plan.shards) plan.todo.push_back(sh.index);
  }
  const std::string job = config.slurm.job_name;
  plan.sweep_path = (SlurmDir(config) / "sweep.yaml").string();
  if (!plan.todo.empty()) {
    plan.array_path = (SlurmDir(config) / (job + "_array.sh")).string();
    plan.array_script = ArrayScript(config, plan.shards, plan.todo);
  }
  plan.merge_path = (SlurmDir(config) / (job + "_merge.sh")).string();
  plan.merge_script = MergeScript(config, plan.sweep_path);
  return plan;
}

SlurmSubmission SubmitSlurm(const RolloutConfig& config, const SlurmPlan& plan) {
  const fs::path out = config.out_dir;
  fs::create_directories(SlurmDir(config) / "logs");
  if (!config.resume) {
    fs::remove_all(ShardsDir(config));
    WriteFile(out / "episodes.jsonl", "");
    WriteFile(out / "results.jsonl", "");
  }
  const LoggedEpisodes logged(config.out_dir);
  for (int i : plan.todo) {
    const SlurmShard& sh = plan.shards[static_cast<size_t>(i)];
    fs::create_directories(sh.dir);
    RolloutConfig c = config;
    c.out_dir = sh.dir;
    c.samplers = {sh.run.spec.sampler};
    c.action_horizons = {sh.run.spec.action_horizon};
    c.drift_speeds = {sh.run.spec.drift};
    c.seed = sh.first_seed;
    c.episodes = sh.episodes;
    c.resume = true;  // a re-run task continues its own shard
    WriteFile(fs::path(sh.dir) / "shard.yaml",
              "# One shard of " + config.out_dir + ", written by sgad-rollout --slurm.\n" + ConfigToYaml(c));
    // Episodes of the shard's seeds logged elsewhere (the sweep's own file, another
    // shard size) go into its log, so that the task runs only the rest.
    const fs::path own = fs::path(sh.dir) / "episodes.jsonl";
    bool partial = false;
    const std::vector<LoggedEpisode> own_lines = ReadEpisodeLog(own.string(), &partial);
    std::set<int64_t> mine;
    for (const LoggedEpisode& e : own_lines) {
      if (e.run == sh.run.label && e.config_hash == sh.run.config_hash) mine.insert(e.episode.seed);
    }
    if (partial) {  // a task killed while writing: drop its cut line before appending
      std::string whole;
      for (const LoggedEpisode& e : own_lines) whole += EpisodeJson(e.episode, e.run, e.config_hash) + "\n";
      WriteFile(own, whole);
    }
    std::string text;
    for (const LoggedEpisode& e : logged.Of(sh)) {
      if (!mine.count(e.episode.seed)) text += EpisodeJson(e.episode, e.run, e.config_hash) + "\n";
    }
    if (!text.empty()) {
      std::ofstream append(own, std::ios::app);
      append << text;
      if (!append) throw RolloutError("cannot write " + own.string());
    }
    fs::remove(fs::path(sh.dir) / "status");
  }
  WriteFile(plan.sweep_path, "# The sweep as submitted by sgad-rollout --slurm (read by its merge job).\n" +
                                 ConfigToYaml(config));
  WriteFile(plan.merge_path, plan.merge_script);
  SlurmSubmission sub;
  std::vector<std::string> after = config.slurm.merge_after;
  if (!plan.todo.empty()) {
    WriteFile(plan.array_path, plan.array_script);
    sub.array_job = ParseJobId(RunCommand({"sbatch", "--parsable", plan.array_path}), plan.array_path);
    after.insert(after.begin(), sub.array_job);
  }
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  if (!after.empty()) argv.push_back(fmt::format("--dependency=afterok:{}", fmt::join(after, ":")));
  argv.push_back(plan.merge_path);
  sub.merge_job = ParseJobId(RunCommand(argv), plan.merge_path);
  return sub;
}

std::vector<RunSummary> MergeShards(const RolloutConfig& config) {
  const std::vector<SlurmShard> shards = PlanShards(config);
  const LoggedEpisodes logged(config.out_dir);
  int missing = 0;
  const std::string incomplete = DescribeIncomplete(shards, logged, &missing);
  if (missing > 0) {
    throw RolloutError(fmt::format("{}: {} of {} shards have episodes missing:{}", config.out_dir, missing,
                                   shards.size(), incomplete));
  }
  const std::vector<PlannedRun> runs = PlanRuns(config);
  std::set<std::string> keys, labels;
  for (const PlannedRun& r : runs) {
    keys.insert(RunKey(r.label, r.config_hash));
    labels.insert(r.label);
  }
  // The shards' wall time per run, from their results.jsonl.
  std::map<std::string, double> wall;
  for (const SlurmShard& sh : shards) {
    std::ifstream in(fs::path(sh.dir) / "results.jsonl");
    for (std::string line; std::getline(in, line);) {
      const Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded() || !j.is_object() || j.value("run", "") != sh.run.label) continue;
      wall[sh.run.label] += j.value("wall_s", 0.0);
    }
  }
  const fs::path out = config.out_dir;
  std::string episodes_text;
  for (const LoggedEpisode& e : ReadEpisodeLog((out / "episodes.jsonl").string())) {
    if (!keys.count(RunKey(e.run, e.config_hash))) {
      episodes_text += EpisodeJson(e.episode, e.run, e.config_hash) + "\n";
    }
  }
  std::string results_text;
  {
    std::ifstream in(out / "results.jsonl");
    for (std::string line; std::getline(in, line);) {
      const Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded() || !j.is_object()) continue;
      if (!j.contains("run") || !j["run"].is_string() || !labels.count(j["run"].get<std::string>())) {
        results_text += line + "\n";
      }
    }
  }
  std::vector<RunSummary> summaries;
  for (const PlannedRun& r : runs) {
    std::vector<EpisodeOutcome> episodes;
    for (int j = 0; j < config.episodes; ++j) {
      const LoggedEpisode* e = logged.Find(r, config.seed + j);
      SGAD_DEMAND(e != nullptr);  // every shard is complete
      episodes.push_back(e->episode);
      episodes_text += EpisodeJson(e->episode, r.label, r.config_hash) + "\n";
    }
    RunSummary s = Summarize(config.task, r.spec, std::move(episodes));
    s.wall_s = wall[r.label];
    s.config_hash = r.config_hash;
    results_text += s.Json() + "\n";
    summaries.push_back(std::move(s));
  }
  // Written under temporary names and renamed, so a merge killed halfway leaves the
  // earlier files whole.
  WriteFile(out / "episodes.jsonl.merging", episodes_text);
  WriteFile(out / "results.jsonl.merging", results_text);
  fs::rename(out / "episodes.jsonl.merging", out / "episodes.jsonl");
  fs::rename(out / "results.jsonl.merging", out / "results.jsonl");
  return summaries;
}

void WaitSlurm(const RolloutConfig& config, const SlurmSubmission& submission, std::chrono::seconds timeout,
               std::chrono::milliseconds poll) {
  std::vector<std::string> ids;
  if (!submission.array_job.empty()) ids.push_back(submission.array_job);
  ids.push_back(submission.merge_job);
  const std::string list = fmt::format("{}", fmt::join(ids, ","));
  const std::set<std::string> terminal = {"COMPLETED", "FAILED",    "CANCELLED", "TIMEOUT",      "NODE_FAIL",
                                          "PREEMPTED", "BOOT_FAIL", "DEADLINE",  "OUT_OF_MEMORY"};
  const auto deadline = Clock::now() + timeout;
  std::string merge_state;
  while (true) {
    const CommandResult r = RunCommand({"squeue", "-h", "-t", "all", "-o", "%i %T", "-j", list});
    if (r.code != 0) {
      // squeue forgets ended jobs after the cluster's MinJobAge ("Invalid job id").
      if (r.output.find("Invalid job id") != std::string::npos) break;
      throw RolloutError(fmt::format("squeue failed (exit {}):\n{}", r.code, r.output));
    }
    bool active = false;
    merge_state.clear();
    std::istringstream in(r.output);
    for (std::string id, state; in >> id >> state;) {
      if (id == submission.merge_job) merge_state = state;
      if (!terminal.count(state)) active = true;
    }
    if (!active) break;
    if (Clock::now() >= deadline) {
      throw RolloutError(fmt::format("jobs {} still queued or running after {} s (squeue: {})", list,
                                     timeout.count(), r.output));
    }
    std::this_thread::sleep_for(poll);
  }
  const std::vector<SlurmShard> shards = PlanShards(config);
  const LoggedEpisodes logged(config.out_dir);
  int missing = 0;
  const std::string incomplete = DescribeIncomplete(shards, logged, &missing);
  if (missing > 0) {
    throw RolloutError(fmt::format("{} of {} shards did not complete (merge job {} {}):{}", missing, shards.size(),
                                   submission.merge_job, merge_state.empty() ? "gone" : merge_state, incomplete));
  }
  if (!merge_state.empty() && merge_state != "COMPLETED") {
    throw RolloutError(fmt::format("every shard completed, but the merge job {} ended {}; its log: {}",
                                   submission.merge_job, merge_state, (SlurmDir(config) / "merge.log").string()));
  }
}

}  // namespace sgad
