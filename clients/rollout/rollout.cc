#include "clients/rollout/rollout.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "clients/rollout/child_process.h"
#include "common/messages/translate.h"
#include "common/json/json.h"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"
#include "service/lcm/policy_node_config.h"
#include "service/samplers/registry.h"
#include "simulator/lcm/sim_node_config.h"
#include "simulator/task_catalog.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The simulator override that every run sends first: the task's default control, unless
/// the config's sim_overrides name another.
constexpr char kDefaultControl[] = "task_config.control=";

/// "1.5" -> "1p5", "-1" -> "m1": a number as a file-name part.
std::string FileNumber(double v) {
  std::string s = fmt::format("{:g}", v);
  std::replace(s.begin(), s.end(), '.', 'p');
  if (!s.empty() && s[0] == '-') s[0] = 'm';
  return s;
}

/// Whether the sampler's beta means anything (only guiding samplers have one).
bool Guided(const SamplerConfig& s) { return FindSampler(s.name).traits.guides; }

/// `base` if it does not exist yet, else base with _2, _3, ... before the extension.
std::string FreshPath(const fs::path& base) {
  if (!fs::exists(base)) return base.string();
  for (int i = 2;; ++i) {
    fs::path p = base.parent_path() / fmt::format("{}_{}{}", base.stem().string(), i,
                                                  base.extension().string());
    if (!fs::exists(p)) return p.string();
  }
}

std::string ThisExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw RolloutError("cannot write " + path.string());
}

/// The sampler's settings as key -> scalar text (name and num_samples left out).
std::map<std::string, std::string> SettingsText(const SamplerConfig& sampler) {
  internal::YamlWriteArchive archive;
  const_cast<SamplerConfig&>(sampler).Visit(archive);
  std::map<std::string, std::string> out;
  for (const auto& kv : archive.node()) {
    const std::string key = kv.first.Scalar();
    if (key == "name" || key == "num_samples") continue;
    out[key] = kv.second.IsScalar() ? kv.second.Scalar() : YAML::Dump(kv.second);
  }
  return out;
}

/// "_go-aligned_gi-noise": one part per setting (other than beta) that differs from the
/// sampler's defaults, the initials of its key and its value.
std::string SettingsSuffix(const SamplerConfig& sampler) {
  const std::map<std::string, std::string> now = SettingsText(sampler);
  const std::map<std::string, std::string> defaults =
      SettingsText(SamplerConfig(sampler.name, sampler.num_samples));
  std::string out;
  for (const auto& [key, value] : now) {
    if (key == "beta") continue;
    const auto it = defaults.find(key);
    if (it != defaults.end() && it->second == value) continue;
    std::string initials;
    bool start = true;
    for (char ch : key) {
      if (ch == '_') {
        start = true;
      } else if (start) {
        initials += ch;
        start = false;
      }
    }
    std::string v = value == "true" ? "1" : value == "false" ? "0" : value;
    std::replace(v.begin(), v.end(), '.', 'p');
    std::replace(v.begin(), v.end(), '_', 'x');
    out += "_" + initials + "-" + v;
  }
  return out;
}

uint64_t Fnv1a(const std::string& bytes, uint64_t h = 14695981039346656037ull) {
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RolloutError("cannot read " + path + " to hash the configuration");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

std::string RunSpec::Label() const {
  return fmt::format("{}_n{}{}_h{}_d{}{}", sampler.name, sampler.num_samples,
                     Guided(sampler) ? "_b" + FileNumber(sampler.Report().beta) : std::string(),
                     action_horizon, FileNumber(drift),
                     Guided(sampler) ? SettingsSuffix(sampler) : std::string());
}

/// The sampler's settings as they enter a configuration hash: its YAML, less the lines of
/// settings added after results were first committed (the adaptive beta rule's, delay_aware) while they
/// hold their defaults, so a sweep committed before they existed still resumes (its
/// episodes keep their hash) and a run that uses them hashes differently.
std::string HashedSamplerYaml(const SamplerConfig& sampler) {
  static const std::set<std::string> kLate = {
      "beta_rule",       "consistency_target", "consistency_gain", "beta_factor_min",
      "beta_factor_max", "motion_gain",        "motion_step",      "motion_smoothing",
      "delay_aware"};
  const std::string defaults = ConfigToYaml(SamplerConfig(sampler.name, sampler.num_samples));
  std::set<std::string> default_lines;
  {
    std::istringstream in(defaults);
    for (std::string line; std::getline(in, line);) default_lines.insert(line);
  }
  const std::string yaml = ConfigToYaml(sampler);
  std::istringstream in(yaml);
  std::string out;
  bool first = true;
  for (std::string line; std::getline(in, line);) {
    const size_t start = line.find_first_not_of(' '), colon = line.find(':');
    const std::string key = start != std::string::npos && colon != std::string::npos && colon > start
                                ? line.substr(start, colon - start)
                                : std::string();
    if (kLate.count(key) && default_lines.count(line)) continue;
    if (!first) out += "\n";
    out += line;
    first = false;
  }
  if (!yaml.empty() && yaml.back() == '\n') out += "\n";
  return out;
}

std::string ConfigHash(const RolloutConfig& config, const RunSpec& spec,
                       const std::vector<std::string>& sim_overrides) {
  std::string text = "task=" + config.task + "\nsampler=" + HashedSamplerYaml(spec.sampler) + "\n";
  for (const std::string& o : sim_overrides) {
    // The reset to the task's default control changes nothing a run does, so runs keep the
    // hashes they had before it was sent; a control named in sim_overrides counts.
    if (o != kDefaultControl) text += "sim:" + o + "\n";
  }
  // Absent at 0, so runs without an added delay keep the hashes they always had.
  if (config.network_delay_ms > 0) text += fmt::format("network_delay_ms={}\n", config.network_delay_ms);
  for (const std::string* p : {&config.checkpoint, &config.weak_checkpoint, &config.policy_config}) {
    text += "file:";
    if (!p->empty()) text += fmt::format("{:016x}", Fnv1a(FileBytes(*p)));
    text += "\n";
  }
  return fmt::format("{:016x}", Fnv1a(text));
}

std::vector<LoggedEpisode> ReadEpisodeLog(const std::string& path, bool* partial) {
  if (partial) *partial = false;
  std::vector<LoggedEpisode> out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t pos = 0;
  int number = 0;
  while (pos < all.size()) {
    const size_t nl = all.find('\n', pos);
    const bool complete = nl != std::string::npos;
    const std::string line = all.substr(pos, complete ? nl - pos : std::string::npos);
    pos = complete ? nl + 1 : all.size();
    ++number;
    const bool last = pos >= all.size();
    if (line.empty() && complete) continue;
    const Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    const bool ok = complete && !j.is_discarded() && j.is_object() && j.contains("run") &&
                    j.contains("seed") && j.contains("score");
    if (!ok) {
      if (last) {  // cut short by a kill while writing
        if (partial) *partial = true;
        break;
      }
      throw RolloutError(fmt::format("{} line {}: not an episode line: {}", path, number, line));
    }
    LoggedEpisode e;
    e.run = j.at("run").get<std::string>();
    e.config_hash = j.value("config", std::string());
    e.episode.client_id = j.value("client", std::string());
    e.episode.seed = j.at("seed").get<int64_t>();
    e.episode.steps = j.value("steps", 0);
    e.episode.score = j.at("score").get<double>();
    e.episode.success = j.value("success", false);
    e.episode.held_steps = j.value("held_steps", 0);
    e.episode.late_chunks = j.value("late_chunks", 0);
    e.episode.delay_steps_mean = j.value("delay_steps_mean", 0.0);  // absent before 2026-12-22
    e.episode.delay_steps_max = j.value("delay_steps_max", 0);
    e.episode.diverged = j.value("diverged", false);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<RunSpec> ExpandRuns(const RolloutConfig& config) {
  if (config.samplers.empty()) throw ConfigError("rollout: 'samplers' is empty");
  if (config.action_horizons.empty()) throw ConfigError("rollout: 'action_horizons' is empty");
  if (config.drift_speeds.empty()) throw ConfigError("rollout: 'drift_speeds' is empty");
  std::vector<RunSpec> runs;
  for (const SamplerConfig& s : config.samplers) {
    for (int h : config.action_horizons) {
      for (double d : config.drift_speeds) runs.push_back(RunSpec{s, h, d});
    }
  }
  return runs;
}

RunSummary Summarize(const std::string& task, const RunSpec& spec, std::vector<EpisodeOutcome> episodes) {
  RunSummary s;
  s.task = task;
  s.spec = spec;
  std::sort(episodes.begin(), episodes.end(),
            [](const EpisodeOutcome& a, const EpisodeOutcome& b) { return a.seed < b.seed; });
  std::vector<double> scores;
  int successes = 0;
  for (const EpisodeOutcome& e : episodes) {
    scores.push_back(e.score);
    successes += e.success ? 1 : 0;
    s.held_steps += e.held_steps;
    s.late_chunks += e.late_chunks;
    s.delay_steps_mean += e.delay_steps_mean;
    s.delay_steps_max = std::max(s.delay_steps_max, e.delay_steps_max);
    s.diverged += e.diverged ? 1 : 0;
  }
  if (!episodes.empty()) s.delay_steps_mean /= static_cast<double>(episodes.size());
  s.score = MeanCi95(scores);
  s.success = WilsonCi95(successes, static_cast<int>(episodes.size()));
  s.episodes = std::move(episodes);
  return s;
}

std::string PlannedHashesJson(const std::vector<PlannedRun>& runs) {
  std::string out;
  for (const PlannedRun& r : runs) out += JsonLine(sgad::Json{{"run", r.label}, {"config", r.config_hash}}) + "\n";
  return out;
}

std::string EpisodeJson(const EpisodeOutcome& e, const std::string& run, const std::string& config_hash) {
  sgad::Json j = {{"run", run}};
  if (!config_hash.empty()) j["config"] = config_hash;
  j.update(sgad::Json{{"client", e.client_id},
                             {"seed", e.seed},
                             {"steps", e.steps},
                             {"score", e.score},
                             {"success", e.success},
                             {"held_steps", e.held_steps},
                             {"late_chunks", e.late_chunks},
                             {"delay_steps_mean", e.delay_steps_mean},
                             {"delay_steps_max", e.delay_steps_max},
                             {"diverged", e.diverged}});
  return JsonLine(j);
}

std::string RunSummary::Json() const {
  // Settings print as they were given (beta 40, drift 1.5); statistics at full precision.
  sgad::Json j = {{"task", task},
                  {"sampler", spec.sampler.name},
                  {"samples", spec.sampler.num_samples},
                  {"beta", JsonNumber(Guided(spec.sampler) ? spec.sampler.Report().beta : 0.0)},
                  {"horizon", spec.action_horizon},
                  {"drift", JsonNumber(spec.drift)},
                  {"episodes", episodes.size()},
                  {"score", score.mean},
                  {"success_rate", success.rate},
                  {"ci95", score.ci95},
                  {"success_ci95", {success.low, success.high}},
                  {"held_steps", held_steps},
                  {"late_chunks", late_chunks},
                  {"delay_steps_mean", delay_steps_mean},
                  {"delay_steps_max", delay_steps_max},
                  {"diverged", diverged},
                  {"wall_s", RoundTo(wall_s, 1)}};
  if (!record_path.empty()) j["record"] = record_path;
  j["run"] = spec.Label();
  if (!config_hash.empty()) j["config"] = config_hash;
  return JsonLine(j);
}

std::string FormatTable(const std::vector<RunSummary>& runs) {
  std::string out = fmt::format("{:<8} {:<16} {:>3} {:>6} {:>3} {:>5} {:>4}  {:<15}  {:<21} {:>5}\n",
                                "task", "sampler", "N", "beta", "h", "drift", "K", "score (95% CI)",
                                "success (95% CI)", "held");
  for (const RunSummary& r : runs) {
    out += fmt::format(
        "{:<8} {:<16} {:>3} {:>6} {:>3} {:>5g} {:>4}  {:<15}  {:<21} {:>5}\n", r.task,
        r.spec.sampler.name, r.spec.sampler.num_samples,
        Guided(r.spec.sampler) ? fmt::format("{:g}", r.spec.sampler.Report().beta) : std::string("-"),
        r.spec.action_horizon, r.spec.drift, r.episodes.size(),
        fmt::format("{:.3f} +- {:.3f}", r.score.mean, r.score.ci95),
        fmt::format("{:.2f} [{:.2f}, {:.2f}]", r.success.rate, r.success.low, r.success.high),
        r.held_steps);
  }
  // Episodes the physics ended early count as failed, with the score they had: say so.
  for (const RunSummary& r : runs) {
    if (r.diverged > 0) {
      out += fmt::format("{}: {} of {} episodes ended early when the physics diverged (failed, scored as they "
                         "stood)\n",
                         r.spec.Label(), r.diverged, r.episodes.size());
    }
  }
  return out;
}

std::vector<PairedDifference> PairedDifferences(const std::vector<RunSummary>& runs) {
  std::vector<PairedDifference> out;
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunSummary& r = runs[i];
    const RunSummary* base = nullptr;
    for (size_t j = 0; j < runs.size() && base == nullptr; ++j) {
      const RunSummary& b = runs[j];
      if (b.spec.action_horizon == r.spec.action_horizon && b.spec.drift == r.spec.drift) base = &b;
    }
    if (base == nullptr || base == &r || base->spec.Label() == r.spec.Label()) continue;
    std::map<int64_t, double> base_scores;
    for (const EpisodeOutcome& e : base->episodes) base_scores[e.seed] = e.score;
    std::vector<double> diffs;
    for (const EpisodeOutcome& e : r.episodes) {
      const auto it = base_scores.find(e.seed);
      if (it != base_scores.end()) diffs.push_back(e.score - it->second);
    }
    if (diffs.empty()) continue;
    PairedDifference d;
    d.label = r.spec.Label();
    d.baseline = base->spec.Label();
    d.pairs = static_cast<int>(diffs.size());
    d.score = MeanCi95(diffs);
    out.push_back(d);
  }
  return out;
}

std::string FormatPaired(const std::vector<PairedDifference>& diffs) {
  std::string out;
  for (const PairedDifference& d : diffs) {
    out += fmt::format("{} - {}: {:+.3f} +- {:.3f} (score, paired over {} seeds)\n", d.label, d.baseline,
                       d.score.mean, d.score.ci95, d.pairs);
  }
  return out;
}

// ---------------------------------------------------------------------------------------

struct EpisodeDriver::Pending {
  std::string client;
  std::vector<int64_t> seeds;  // still to run, in order
  bool active = false;         // a RESET for seeds.front() is out
  bool started = false;        // the client acknowledged it (RESET/START event)
  SimCommand command;
  Clock::time_point first_sent, last_sent;
};

EpisodeDriver::EpisodeDriver(Transport& transport, const Channels& channels)
    : transport_(transport), channels_(channels) {
  subs_.push_back(SubscribeMessages<EpisodeEvent>(
      transport_, channels_.episode,
      [this](const EpisodeEvent& m, const MessageInfo&) { events_.push_back(m); }));
  subs_.push_back(transport_.Subscribe<process_config_t>(
      channels_.config, [this](const process_config_t& m, const MessageInfo&) {
        // Bounded: a flood of made-up instance ids cannot grow the map.
        if (configured_.size() < 4096 || configured_.count(m.instance_id)) configured_[m.instance_id] = true;
      }));
  subs_.push_back(transport_.Subscribe<policy_status_t>(
      channels_.status, [this](const policy_status_t&, const MessageInfo&) { policy_seen_ = true; }));
  SubscribeOptions any;
  any.regex = true;
  subs_.push_back(SubscribeMessages<ActionChunk>(
      transport_, channels_.action_prefix + ".*",
      [this](const ActionChunk& m, const MessageInfo&) {
        if (served_.size() >= 4096 && !served_.count(m.client_id)) return;  // bounded
        served_[m.client_id] = fmt::format("{} n={} beta={:g}", m.sampler.name,
                                           m.sampler.num_samples, m.sampler.beta);
      },
      any));
}

int64_t EpisodeDriver::rejected_messages() const {
  int64_t n = 0;
  for (SubscriptionId s : subs_) {
    const SubscriptionStats st = transport_.stats(s);
    n += st.decode_errors + st.handler_errors;
  }
  return n;
}

EpisodeDriver::~EpisodeDriver() {
  for (SubscriptionId s : subs_) transport_.Unsubscribe(s);
}

void EpisodeDriver::WaitReady(const std::vector<std::string>& configured,
                              std::chrono::milliseconds timeout, const Check& check) {
  policy_seen_ = false;  // heartbeats and configs of earlier processes do not count
  configured_.clear();
  const auto deadline = Clock::now() + timeout;
  while (true) {
    std::vector<std::string> missing;
    if (!policy_seen_) missing.push_back("the policy service (no heartbeat on " + channels_.status + ")");
    for (const std::string& c : configured) {
      if (!configured_.count(c)) missing.push_back(c + " (no config on " + channels_.config + ")");
    }
    if (missing.empty()) return;
    if (Clock::now() >= deadline) {
      std::string list;
      for (const std::string& m : missing) list += "\n  " + m;
      throw RolloutError(fmt::format("not ready after {:.0f} s, waiting for:{}\n(LCM at {})",
                                     std::chrono::duration<double>(timeout).count(), list,
                                     transport_.url()));
    }
    if (check) check();
    HandleSurviving(transport_, std::chrono::milliseconds(50), "sgad-rollout", &handler_errors_);
  }
}

void EpisodeDriver::Acknowledge(const std::string& client, int64_t episode_id) {
  EpisodeAck a;
  a.utime = NowUtime();
  a.seq = ack_seq_++;
  a.sender = "rollout";
  a.client_id = client;
  a.episode_id = episode_id;
  PublishMessage(transport_, channels_.episode_ack, a);
}

void EpisodeDriver::Send(Pending& p) {
  // Re-sends are byte-identical (same seq and utime), which is how simulators spot them.
  PublishMessage(transport_, channels_.sim_command, p.command);
  p.last_sent = Clock::now();
}

std::vector<EpisodeOutcome> EpisodeDriver::Run(const std::vector<std::string>& clients,
                                              const std::vector<int64_t>& seeds,
                                              const std::vector<std::string>& overrides,
                                              std::chrono::milliseconds episode_timeout,
                                              std::chrono::milliseconds resend_period,
                                              const Check& check, const Progress& progress) {
  if (clients.empty()) throw RolloutError("no simulator clients to run episodes on");
  std::vector<Pending> pending(clients.size());
  for (size_t m = 0; m < clients.size(); ++m) pending[m].client = clients[m];
  for (size_t i = 0; i < seeds.size(); ++i) pending[i % clients.size()].seeds.push_back(seeds[i]);

  const auto start_next = [&](Pending& p) {
    p.active = !p.seeds.empty();
    p.started = false;
    if (!p.active) return;
    p.command = SimCommand();
    p.command.utime = NowUtime();
    p.command.seq = command_seq_++;
    p.command.client_id = p.client;
    p.command.kind = SimCommandKind::kReset;
    p.command.seed = p.seeds.front();
    p.command.overrides = overrides;
    p.first_sent = Clock::now();
    Send(p);
  };
  events_.clear();
  served_.clear();
  for (Pending& p : pending) start_next(p);

  std::vector<EpisodeOutcome> results;
  std::set<std::pair<std::string, int64_t>> taken;  // (client, episode) of every END taken
  std::map<int64_t, int> late_attempts;              // lockstep: runs of a seed that were late
  auto last_progress = Clock::now();
  while (results.size() < seeds.size()) {
    HandleSurviving(transport_, std::chrono::milliseconds(20), "sgad-rollout", &handler_errors_);
    for (const EpisodeEvent& e : events_) {
      const EpisodeOutcome& r = e.outcome;
      if (taken.count({r.client_id, r.episode_id})) {
        // A re-sent END (our acknowledgement was lost), or a late START of an episode
        // already ended, e.g. one not taken whose seed is running again: not this run's.
        if (e.kind == EpisodeEventKind::kEnd) Acknowledge(r.client_id, r.episode_id);
        continue;
      }
      for (Pending& p : pending) {
        if (!p.active || p.client != r.client_id || p.seeds.front() != r.seed) continue;
        if (e.kind == EpisodeEventKind::kEnd) {
          // An END before this command's RESET/START is the end of an episode the
          // command interrupted.
          if (!p.started) continue;
          taken.insert({r.client_id, r.episode_id});
          Acknowledge(r.client_id, r.episode_id);
          if (r.chunks_accepted == 0 && r.chunks_refused > 0) {
            throw RolloutError(fmt::format(
                "seed {} on '{}': the simulator refused all {} chunks of the episode and took "
                "none (its log says why: another action size, non-finite actions, or chunks "
                "too short for h); a model trained on another task or control (a "
                "position-trained gripper model needs sim_overrides: "
                "[task_config.control=position]) answers this way",
                r.seed, r.client_id, r.chunks_refused));
          }
          if (redo_late_ > 0 && r.late_chunks > 0) {
            const int attempt = ++late_attempts[r.seed];
            if (attempt >= redo_late_) {
              throw RolloutError(fmt::format(
                  "seed {} on '{}': {} runs each waited out the simulator's chunk timeout (a "
                  "lockstep episode that does would not reproduce); is the policy service "
                  "stalled, or is the simulators' chunk_timeout_s shorter than one decision?",
                  r.seed, r.client_id, attempt));
            }
            spdlog::warn("seed {} on '{}': {} waits ran out the chunk timeout, so the episode "
                         "would not reproduce; running it again (run {} of at most {})",
                         r.seed, r.client_id, r.late_chunks, attempt + 1, redo_late_);
            last_progress = Clock::now();
            start_next(p);  // the same seed
            continue;
          }
          results.push_back(r);
          last_progress = Clock::now();
          if (progress) progress(r, static_cast<int>(results.size()), static_cast<int>(seeds.size()));
          p.seeds.erase(p.seeds.begin());
          start_next(p);
        } else {
          p.started = true;
        }
      }
    }
    events_.clear();
    const auto now = Clock::now();
    for (Pending& p : pending) {
      if (!p.active || p.started) continue;
      if (now - p.first_sent > episode_timeout) {
        throw RolloutError(fmt::format(
            "simulator '{}' did not acknowledge its RESET (seed {}) within {:.0f} s: is it running "
            "in command mode (episodes: 0) on {}?",
            p.client, p.seeds.front(), std::chrono::duration<double>(episode_timeout).count(),
            transport_.url()));
      }
      if (now - p.last_sent > resend_period) Send(p);  // the same command: sims drop repeats
    }
    if (now - last_progress > episode_timeout) {
      throw RolloutError(fmt::format("no episode ended for {:.0f} s ({} of {} done)",
                                     std::chrono::duration<double>(episode_timeout).count(),
                                     results.size(), seeds.size()));
    }
    if (check) check();
  }
  return results;
}

void EpisodeDriver::Shutdown(const std::vector<std::string>& clients) {
  for (const std::string& c : clients) {
    SimCommand m;
    m.utime = NowUtime();
    m.seq = command_seq_++;
    m.client_id = c;
    m.kind = SimCommandKind::kShutdown;
    PublishMessage(transport_, channels_.sim_command, m);
  }
}

// ---------------------------------------------------------------------------------------

namespace {

/// The processes of one spawned configuration.
struct RunProcesses {
  std::unique_ptr<ChildProcess> policy, logger, relay;
  std::vector<std::unique_ptr<ChildProcess>> sims;

  /// Throws RolloutError if any of them has exited.
  void Check() {
    const auto check = [](ChildProcess* p) {
      if (p != nullptr && !p->Running()) {
        throw RolloutError(fmt::format("{} exited early (status {}); the end of its log {}:\n{}",
                                       fs::path(p->name()).filename().string(), p->Wait({}),
                                       p->log_path(), p->LogTail()));
      }
    };
    check(policy.get());
    check(logger.get());
    check(relay.get());
    for (auto& s : sims) check(s.get());
  }
};

/// Whether two LCM URLs would hear each other's traffic: the same transport, group and
/// port (the options after '?', such as ttl, do not make another group), or two udpm
/// URLs on one port (LCM 1.3 hears every group on its port).
bool SameGroup(const std::string& a, const std::string& b) {
  if (a.substr(0, a.find('?')) == b.substr(0, b.find('?'))) return true;
  return UdpmPort(a) >= 0 && UdpmPort(a) == UdpmPort(b);
}

std::vector<std::string> SimOverrides(const RolloutConfig& config, const RunSpec& spec,
                                      const std::string& drift_target) {
  std::vector<std::string> o = {
      "task=" + config.task,
      kDefaultControl,  // a long-running simulator forgets an earlier run's control
      "clock=" + config.clock,
      fmt::format("action_horizon={}", spec.action_horizon),
      "task_config.drift.target=" + (spec.drift == 0.0 ? std::string("none") : drift_target),
      fmt::format("task_config.drift.velocity_x={}", spec.drift),
      fmt::format("task_config.drift.velocity_y={}", spec.drift),
  };
  o.insert(o.end(), config.sim_overrides.begin(), config.sim_overrides.end());
  return o;
}

}  // namespace

std::vector<PlannedRun> PlanRuns(const RolloutConfig& config) {
  ValidateConfig(config);
  const std::vector<RunSpec> specs = ExpandRuns(config);
  // The task name and drift target are checked here, before anything starts.
  const TaskInfo& task = FindTaskInfo(config.task);
  const bool drifts = std::any_of(config.drift_speeds.begin(), config.drift_speeds.end(),
                                  [](double d) { return d != 0.0; });
  std::string drift_target = "none";
  if (drifts || !config.drift_target.empty()) {
    try {
      drift_target = ResolveDriftTarget(task, config.drift_target);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("rollout.drift_target: ") + e.what());
    }
  }
  for (const std::string& o : config.sim_overrides) {
    const std::string key = "task_config.control=";
    if (o.rfind(key, 0) != 0) continue;
    try {
      ResolveControl(task, o.substr(key.size()));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("rollout.sim_overrides: ") + e.what());
    }
  }
  if (!config.lcm.publish_url.empty() && config.lcm.publish_url != config.lcm.url) {
    throw ConfigError("rollout.lcm.publish_url: the runner, the policy and the simulators it starts "
                      "share one URL (lcm.url); leave publish_url empty (use sim_url with "
                      "network_delay_ms to split the policy's side from the simulators')");
  }
  if (config.network_delay_ms > 0) {
    if (!config.spawn) {
      throw ConfigError("rollout.network_delay_ms: needs spawn (the runner starts the relay with the "
                        "simulators it starts)");
    }
    if (config.sim_url.rfind("udpm://", 0) != 0) {
      throw ConfigError("rollout.sim_url: a udpm:// URL for the simulators is required with "
                        "network_delay_ms (got '" + config.sim_url + "')");
    }
    if (!config.lcm.url.empty() && SameGroup(config.sim_url, config.lcm.url)) {
      throw ConfigError("rollout.sim_url: must use another port than lcm.url (" + config.lcm.url +
                        "; LCM 1.3 hears every group on its port), or no message would cross the relay");
    }
  } else if (!config.sim_url.empty()) {
    throw ConfigError("rollout.sim_url: only used with network_delay_ms > 0");
  }
  if (config.spawn) {
    if (config.checkpoint.empty()) throw ConfigError("rollout.checkpoint: required to start a policy");
    for (const std::string& p : {config.checkpoint, config.weak_checkpoint}) {
      if (!p.empty() && !fs::is_regular_file(p)) throw ConfigError("rollout: no checkpoint file " + p);
    }
    for (const SamplerConfig& s : config.samplers) {
      if (FindSampler(s.name).traits.needs_weak && config.weak_checkpoint.empty()) {
        throw ConfigError("rollout.weak_checkpoint: sampler '" + s.name + "' needs a weak policy");
      }
    }
  }
  std::vector<PlannedRun> runs;
  for (const RunSpec& spec : specs) {
    PlannedRun r;
    r.spec = spec;
    r.label = spec.Label();
    r.sim_overrides = SimOverrides(config, spec, drift_target);
    r.config_hash = ConfigHash(config, spec, r.sim_overrides);
    runs.push_back(std::move(r));
  }
  return runs;
}

std::vector<RunSummary> RunRollout(const RolloutConfig& config, const RolloutProgress& progress,
                                   const std::atomic<bool>* stop) {
  const auto interrupted = [stop] {
    if (stop != nullptr && stop->load()) throw RolloutError("interrupted");
  };
  const std::vector<PlannedRun> runs = PlanRuns(config);
  std::vector<std::string> clients = config.clients;
  if (config.spawn) {
    clients.clear();
    for (int i = 0; i < config.sims; ++i) clients.push_back(fmt::format("rollout{}", i));
  } else if (clients.empty()) {
    throw ConfigError("rollout.clients: name the running simulators (or set spawn: true)");
  }
  const std::string bin = config.bin_dir.empty() ? ThisExecutableDir() : config.bin_dir;
  const fs::path out = config.out_dir;
  fs::create_directories(out);
  const fs::path episodes_path = out / "episodes.jsonl", results_path = out / "results.jsonl";
  std::vector<LoggedEpisode> logged;
  if (config.resume) {
    bool partial = false;
    logged = ReadEpisodeLog(episodes_path.string(), &partial);
    if (partial) {
      spdlog::warn("{}: dropping a partial last line and rewriting the file", episodes_path.string());
      std::string text;
      for (const LoggedEpisode& e : logged) text += EpisodeJson(e.episode, e.run, e.config_hash) + "\n";
      WriteFile(episodes_path, text);
    }
  } else {
    WriteFile(episodes_path, "");
  }
  std::ofstream episodes_log(episodes_path, std::ios::app);
  if (!episodes_log) throw RolloutError("cannot write results into " + out.string());
  // results.jsonl: the lines of other sweeps' runs stay (several sweeps may share out_dir);
  // this sweep's runs are rewritten after each of them, and the earlier line of a run not
  // reached yet stays until it is. A run's wall_s adds this invocation's time to that of
  // the earlier line with the same configuration hash, so resuming loses none of it.
  std::vector<std::string> other_results;
  std::map<std::string, std::string> earlier_line;  // this sweep's runs, by label (same hash)
  std::map<std::string, double> earlier_wall;
  std::map<std::string, uint64_t> earlier_episodes;
  if (config.resume) {
    std::map<std::string, std::string> mine;  // label -> configuration hash
    for (const PlannedRun& r : runs) mine[r.label] = r.config_hash;
    std::ifstream in(results_path);
    for (std::string line; std::getline(in, line);) {
      const Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded() || !j.is_object()) continue;  // e.g. a line cut short
      const auto it = j.contains("run") && j["run"].is_string() ? mine.find(j["run"].get<std::string>())
                                                                : mine.end();
      if (it == mine.end()) {
        other_results.push_back(line);
        continue;
      }
      if (j.contains("config") && j["config"].is_string() && j["config"].get<std::string>() == it->second) {
        earlier_line[it->first] = line;
        if (j.contains("wall_s") && j["wall_s"].is_number() && j.contains("episodes") &&
            j["episodes"].is_number_unsigned()) {
          earlier_wall[it->first] = std::max(0.0, j["wall_s"].get<double>());
          earlier_episodes[it->first] = j["episodes"].get<uint64_t>();
        }
      }
    }
  }
  /// The file: other runs' lines, this sweep's summaries so far, then the earlier lines of
  /// its runs not summarized yet.
  const auto write_results = [&](const std::vector<RunSummary>& summaries) {
    std::string text;
    for (const std::string& line : other_results) text += line + "\n";
    for (const RunSummary& r : summaries) text += r.Json() + "\n";
    for (size_t i = summaries.size(); i < runs.size(); ++i) {
      const auto it = earlier_line.find(runs[i].label);
      if (it != earlier_line.end()) text += it->second + "\n";
    }
    WriteFile(results_path, text);
  };
  write_results({});

  Transport transport(config.lcm);
  EpisodeDriver driver(transport, config.channels);
  if (config.clock == "lockstep") driver.set_redo_late(3);
  std::vector<int64_t> seeds;
  for (int j = 0; j < config.episodes; ++j) seeds.push_back(config.seed + j);
  const auto ms = [](double s) { return std::chrono::milliseconds(static_cast<int64_t>(s * 1000)); };

  std::vector<RunSummary> summaries;
  for (const PlannedRun& run : runs) {
    const auto t0 = Clock::now();
    const RunSpec& spec = run.spec;
    const std::string& label = run.label;
    const std::vector<std::string>& overrides = run.sim_overrides;
    const std::string& hash = run.config_hash;
    // Episodes of this run already logged (resume): the first line of each seed counts.
    std::map<int64_t, EpisodeOutcome> done;
    for (const LoggedEpisode& e : logged) {
      if (e.run == label && e.config_hash == hash) done.emplace(e.episode.seed, e.episode);
    }
    std::vector<EpisodeOutcome> results;
    std::vector<int64_t> todo;
    for (int64_t seed : seeds) {
      const auto it = done.find(seed);
      if (it != done.end()) {
        results.push_back(it->second);
      } else {
        todo.push_back(seed);
      }
    }
    if (!results.empty()) {
      spdlog::info("{}: {} of {} episodes already in {}", label, results.size(), seeds.size(),
                   episodes_path.string());
    }
    RunProcesses procs;
    std::string record_path;
    if (todo.empty()) {
      // Nothing left to run: no process is started.
    } else if (config.spawn) {
      const fs::path dir = out / label;
      fs::create_directories(dir);
      PolicyNodeConfig pc = config.policy_config.empty() ? PolicyNodeConfig{}
                                                         : LoadConfig<PolicyNodeConfig>(config.policy_config);
      pc.lcm = config.lcm;
      pc.channels = config.channels;
      pc.checkpoint = config.checkpoint;
      pc.weak_checkpoint = config.weak_checkpoint;
      pc.server.sampler = spec.sampler;
      pc.server.service_id = "rollout-" + label;
      if (config.network_delay_ms > 0) {
        // First, so a bad URL stops the run before any other process starts, and the
        // simulators' first messages find the relay listening.
        if (SameGroup(config.sim_url, transport.url())) {
          throw ConfigError("rollout.sim_url: " + config.sim_url + " shares the runner's LCM port (" +
                            transport.url() + "; LCM 1.3 hears every group on its port)");
        }
        procs.relay = std::make_unique<ChildProcess>(
            std::vector<std::string>{bin + "/sgad-relay", "--url", transport.url(), "--url", config.sim_url,
                                     "--delay-ms", fmt::format("{}", config.network_delay_ms)},
            (dir / "relay.log").string());
        const auto relay_deadline = Clock::now() + ms(config.ready_timeout_s);
        while (procs.relay->LogTail().find("relay ready") == std::string::npos) {
          interrupted();
          procs.Check();
          if (Clock::now() > relay_deadline) {
            throw RolloutError("sgad-relay did not get ready within ready_timeout_s; its log " +
                               procs.relay->log_path() + ":\n" + procs.relay->LogTail());
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      }
      WriteFile(dir / "policy.yaml", ConfigToYaml(pc));
      procs.policy = std::make_unique<ChildProcess>(
          std::vector<std::string>{bin + "/sgad-policy", "--config", (dir / "policy.yaml").string()},
          (dir / "policy.log").string());
      if (config.record) {
        record_path = FreshPath(out / (label + ".hdf5"));
        std::vector<std::string> logger_argv{bin + "/sgad-logger", "--out", record_path, "--set",
                                             "lcm.url=" + transport.url()};
        if (!config.lcm.key_file.empty()) {
          logger_argv.insert(logger_argv.end(),
                             {"--set", "lcm.key_file=" + config.lcm.key_file, "--set",
                              fmt::format("lcm.max_clock_skew_s={}", config.lcm.max_clock_skew_s), "--set",
                              fmt::format("lcm.max_auth_sessions={}", config.lcm.max_auth_sessions)});
        }
        procs.logger = std::make_unique<ChildProcess>(logger_argv, (dir / "logger.log").string());
      }
      for (const std::string& id : clients) {
        SimNodeConfig sc;
        sc.lcm = config.lcm;
        if (config.network_delay_ms > 0) sc.lcm.url = config.sim_url;
        sc.channels = config.channels;
        sc.client_id = id;
        sc.episodes = 0;  // command mode: this runner sends the seeds
        // END is re-sent until this runner (and the logger) took it: no lost episode.
        sc.end_ack_from = {"rollout"};
        if (config.record) sc.end_ack_from.push_back("logger");
        sc = WithOverrides(sc, overrides);
        WriteFile(dir / (id + ".yaml"), ConfigToYaml(sc));
        procs.sims.push_back(std::make_unique<ChildProcess>(
            std::vector<std::string>{bin + "/sgad-sim", "--config", (dir / (id + ".yaml")).string()},
            (dir / (id + ".log")).string()));
      }
      std::vector<std::string> wait_for = clients;
      if (config.record) wait_for.push_back(record_path);  // the logger's instance id
      driver.WaitReady(wait_for, ms(config.ready_timeout_s), [&] {
        interrupted();
        procs.Check();
      });
    } else {
      driver.WaitReady({}, ms(config.ready_timeout_s), interrupted);
    }
    if (!todo.empty()) {
      const int already = static_cast<int>(results.size());
      std::vector<EpisodeOutcome> fresh = driver.Run(
          clients, todo, overrides, ms(config.episode_timeout_s), ms(config.command_resend_s),
          [&] {
            interrupted();
            procs.Check();
          },
          [&](const EpisodeOutcome& r, int count, int) {
            episodes_log << EpisodeJson(r, label, hash) << std::endl;
            if (progress) progress(spec, r, already + count, static_cast<int>(seeds.size()));
          });
      results.insert(results.end(), fresh.begin(), fresh.end());
    }
    if (config.spawn && !todo.empty()) {
      driver.Shutdown(clients);
      for (auto& s : procs.sims) {
        if (s->Wait(std::chrono::seconds(5)) == -1) s->Stop(std::chrono::seconds(2));
      }
      procs.policy->Stop(std::chrono::seconds(5));
      if (procs.relay) procs.relay->Stop(std::chrono::seconds(5));
      if (procs.logger) {
        const int code = procs.logger->Stop(std::chrono::seconds(30));
        if (code != 0) {
          spdlog::warn("sgad-logger ended with status {}; see {}", code, procs.logger->log_path());
        }
      }
    }
    RunSummary summary = Summarize(config.task, spec, std::move(results));
    summary.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    // The earlier time counts when its episodes are among these (not for a shorter re-run).
    if (const auto it = earlier_wall.find(label);
        it != earlier_wall.end() && earlier_episodes[label] <= summary.episodes.size()) {
      summary.wall_s += it->second;
    }
    summary.record_path = record_path;
    for (const std::string& c : clients) {
      const auto it = driver.served_samplers().find(c);
      if (it != driver.served_samplers().end()) summary.served_sampler = it->second;
    }
    if (config.spawn && !todo.empty() &&
        summary.served_sampler.rfind(spec.sampler.name + " ", 0) != 0) {
      spdlog::warn("{}: the chunks reported sampler '{}'", label, summary.served_sampler);
    }
    summary.config_hash = hash;
    summaries.push_back(std::move(summary));
    write_results(summaries);
  }
  spdlog::info("sgad-rollout: {} messages rejected on its subscriptions", driver.rejected_messages());
  return summaries;
}

}  // namespace sgad
