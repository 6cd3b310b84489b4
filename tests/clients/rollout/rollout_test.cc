// The rollout runner's sweep expansion and summaries (in-process; the LCM side is
// covered by tests/integration/rollout_netns_test.cc).

#include "clients/rollout/rollout.h"
#include "service/samplers/sampler_settings.h"

#include "common/json/json.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <algorithm>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

EpisodeOutcome Episode(int64_t seed, double score, bool success = false) {
  EpisodeOutcome e;
  e.client_id = "sim0";
  e.seed = seed;
  e.score = score;
  e.success = success;
  return e;
}

RunSpec Spec(const std::string& sampler, int h, double drift, double beta = 40.0) {
  RunSpec s;
  s.sampler.name = sampler;
  if (sampler == "selfgad") s.sampler.settings<SelfGadSettings>().beta = beta;
  s.action_horizon = h;
  s.drift = drift;
  return s;
}

/// A PushT sweep that attaches to running processes and names no file (hashes and
/// plans need no checkpoint then).
RolloutConfig PushTWithoutFiles() {
  RolloutConfig config;
  config.task = "push_t";
  config.spawn = false;
  config.checkpoint.clear();
  config.weak_checkpoint.clear();
  config.policy_config.clear();
  return config;
}

}  // namespace

TEST_CASE("a sweep is samplers x horizons x drifts, with unique labels", "[rollout]") {
  RolloutConfig c;
  c.samplers.resize(2);
  c.samplers[1].name = "selfgad";
  c.samplers[1].settings<SelfGadSettings>().beta = 12.5;
  c.action_horizons = {1, 8};
  c.drift_speeds = {0.0, 1.5};
  const std::vector<RunSpec> runs = ExpandRuns(c);
  REQUIRE(runs.size() == 8);
  CHECK(runs[0].Label() == "random_n1_h1_d0");
  CHECK(runs[1].Label() == "random_n1_h1_d1p5");
  CHECK(runs[7].Label() == "selfgad_n1_b12p5_h8_d1p5");
  c.drift_speeds.clear();
  CHECK_THROWS_AS(ExpandRuns(c), ConfigError);
}

TEST_CASE("client ids and record paths with quotes and backslashes round-trip through the JSON lines",
          "[rollout]") {
  const std::string odd = "sim \"0\"\\a\\\"b\n\t\x01";
  EpisodeOutcome e = Episode(7, 0.1 + 0.2);  // a score with all 17 digits
  e.client_id = odd;
  const Json episode = ParseJsonLine(EpisodeJson(e, "run \"x\\y\""), "episode line");
  CHECK(episode.at("client") == odd);
  CHECK(episode.at("run") == "run \"x\\y\"");
  CHECK(episode.at("score").get<double>() == 0.1 + 0.2);  // full precision
  CHECK(episode.at("success") == false);
  RunSummary s = Summarize("push_t", Spec("selfgad", 1, 1.5), {e});
  s.record_path = "/tmp/a \"b\"\\c.hdf5";
  const Json summary = ParseJsonLine(s.Json(), "summary line");
  CHECK(summary.at("record") == "/tmp/a \"b\"\\c.hdf5");
  CHECK(summary.at("drift") == 1.5);
  CHECK(summary.at("score").get<double>() == 0.1 + 0.2);
}

TEST_CASE("a summary averages the episodes' mean delay and keeps the largest", "[rollout]") {
  EpisodeOutcome a = Episode(1, 0.5), b = Episode(2, 0.5);
  a.delay_steps_mean = 1.0;
  a.delay_steps_max = 2;
  b.delay_steps_mean = 2.5;
  b.delay_steps_max = 4;
  const RunSummary s = Summarize("push_t", Spec("rtc", 1, 1.0), {a, b});
  CHECK(s.delay_steps_mean == 1.75);
  CHECK(s.delay_steps_max == 4);
  const Json j = ParseJsonLine(s.Json(), "summary line");
  CHECK(j.at("delay_steps_mean") == 1.75);
  CHECK(j.at("delay_steps_max") == 4);
  CHECK(j.at("diverged") == 0);
  CHECK(FormatTable({s}).find("diverged") == std::string::npos);
  b.diverged = true;
  const RunSummary t = Summarize("push_t", Spec("rtc", 1, 1.0), {a, b});
  CHECK(t.diverged == 1);
  CHECK_THAT(FormatTable({t}), Catch::Contains(t.spec.Label() + ": 1 of 2 episodes ended early when the physics "
                                                                 "diverged"));
}

TEST_CASE("a summary has the mean score, its interval and the success rate", "[rollout]") {
  const RunSummary s = Summarize("push_t", Spec("selfgad", 1, 1.0),
                                 {Episode(3, 0.4), Episode(1, 1.0, true), Episode(2, 0.7)});
  CHECK(s.episodes.front().seed == 1);  // sorted by seed
  CHECK(s.delay_steps_mean == 0.0);
  CHECK(s.score.mean == Approx(0.7));
  CHECK(s.score.ci95 == Approx(4.3027 * 0.3 / std::sqrt(3.0)).epsilon(1e-3));
  CHECK(s.success.rate == Approx(1.0 / 3));
  const std::string json = s.Json();
  // Settings as given, in this order; statistics at full precision.
  CHECK(json.find("{\"task\":\"push_t\",\"sampler\":\"selfgad\",\"samples\":1,\"beta\":40,\"horizon\":1,"
                  "\"drift\":1,\"episodes\":3,\"score\":") == 0);
  const Json parsed = ParseJsonLine(json, "summary");
  CHECK(parsed.at("score").get<double>() == s.score.mean);
  CHECK(parsed.at("success_rate").get<double>() == s.success.rate);
  CHECK(parsed.at("ci95").get<double>() == s.score.ci95);
  CHECK(parsed.at("success_ci95") == Json::array({s.success.low, s.success.high}));
  // beta means nothing to the unguided samplers and is reported as 0.
  CHECK(Summarize("push_t", Spec("random", 1, 1.0), {Episode(1, 0.5)}).Json().find("\"beta\":0,") !=
        std::string::npos);
  const std::string table = FormatTable({s});
  CHECK(table.find("0.700 +- 0.745") != std::string::npos);
  CHECK(table.find("0.33 [0.06, 0.79]") != std::string::npos);
}

TEST_CASE("paired differences compare each sampler with the baseline on shared seeds", "[rollout]") {
  const std::vector<RunSummary> runs = {
      Summarize("push_t", Spec("random", 1, 1.0), {Episode(1, 0.2), Episode(2, 0.5), Episode(3, 0.4)}),
      Summarize("push_t", Spec("selfgad", 1, 1.0), {Episode(1, 0.3), Episode(2, 0.7), Episode(3, 0.5),
                                                     Episode(9, 1.0)}),
      Summarize("push_t", Spec("random", 8, 1.0), {Episode(1, 0.9)}),
  };
  const std::vector<PairedDifference> d = PairedDifferences(runs);
  REQUIRE(d.size() == 1);  // the h=8 run has no other sampler to compare with
  CHECK(d[0].label == "selfgad_n1_b40_h1_d1");
  CHECK(d[0].baseline == "random_n1_h1_d1");
  CHECK(d[0].pairs == 3);  // seed 9 has no partner
  CHECK(d[0].score.mean == Approx((0.1 + 0.2 + 0.1) / 3));
  CHECK(FormatPaired(d).find("selfgad_n1_b40_h1_d1 - random_n1_h1_d1: +0.133 +- ") == 0);
}

}  // namespace sgad

namespace sgad {

TEST_CASE("guided runs whose settings differ from the sampler's defaults get distinct labels",
          "[rollout]") {
  RunSpec a = Spec("selfgad", 1, 1.5, 600.0);
  CHECK(a.Label() == "selfgad_n1_b600_h1_d1p5");
  RunSpec b = a;
  b.sampler.settings<SelfGadSettings>().guidance_overlap = "aligned";
  b.sampler.settings<SelfGadSettings>().guidance_init = "noise";
  b.sampler.settings<SelfGadSettings>().squared_norm = true;
  CHECK(b.Label() == "selfgad_n1_b600_h1_d1p5_gi-noise_go-aligned_sn-1");
  RunSpec p;
  p.sampler.name = "selfgad_proximal";
  p.action_horizon = 1;
  p.drift = 1.5;
  CHECK(p.Label() == "selfgad_proximal_n1_b40_h1_d1p5");
}

TEST_CASE("the episode log reads back bit for bit and tolerates a cut last line", "[rollout]") {
  const std::string path = "/tmp/sgad_rollout_log_test_" + std::to_string(::getpid()) + ".jsonl";
  EpisodeOutcome e = Episode(100001, 0.1 + 0.2, true);  // a score with all 17 digits
  e.steps = 400;
  e.held_steps = 2;
  e.late_chunks = 1;
  e.delay_steps_mean = 1.75;
  e.delay_steps_max = 3;
  e.diverged = true;
  {
    std::ofstream out(path);
    out << EpisodeJson(Episode(100000, 0.75), "random_n1_h1_d0") << "\n";
    out << EpisodeJson(e, "selfgad_n1_b600_h1_d0", "0123456789abcdef") << "\n";
    out << "{\"run\":\"random_n1_h1_d0\",\"seed\":1000";  // killed while writing
  }
  bool partial = false;
  const std::vector<LoggedEpisode> logged = ReadEpisodeLog(path, &partial);
  CHECK(partial);
  REQUIRE(logged.size() == 2);
  CHECK(logged[0].run == "random_n1_h1_d0");
  CHECK(logged[0].config_hash.empty());
  CHECK(logged[1].config_hash == "0123456789abcdef");
  CHECK(logged[1].episode.score == e.score);  // exact
  CHECK(logged[1].episode.seed == 100001);
  CHECK(logged[1].episode.steps == 400);
  CHECK(logged[1].episode.success);
  CHECK(logged[1].episode.held_steps == 2);
  CHECK(logged[1].episode.late_chunks == 1);
  CHECK(logged[1].episode.delay_steps_mean == 1.75);
  CHECK(logged[1].episode.delay_steps_max == 3);
  CHECK(logged[0].episode.delay_steps_max == 0);
  CHECK(logged[1].episode.diverged);
  CHECK_FALSE(logged[0].episode.diverged);
  CHECK(EpisodeJson(logged[1].episode, logged[1].run, logged[1].config_hash) ==
        EpisodeJson(e, "selfgad_n1_b600_h1_d0", "0123456789abcdef"));
  // A bad line in the middle is an error naming the line.
  {
    std::ofstream out(path);
    out << "garbage\n" << EpisodeJson(Episode(1, 0.5), "x") << "\n";
  }
  CHECK_THROWS_WITH(ReadEpisodeLog(path), Catch::Contains("line 1"));
  std::remove(path.c_str());
  CHECK(ReadEpisodeLog(path).empty());  // no file: nothing done yet
}

TEST_CASE("the configuration hash changes with the sampler, the overrides and the checkpoint bytes",
          "[rollout]") {
  const std::string ckpt = "/tmp/sgad_rollout_hash_test_" + std::to_string(::getpid()) + ".h5";
  { std::ofstream(ckpt) << "weights v1"; }
  RolloutConfig c;
  c.checkpoint = ckpt;
  const RunSpec a = Spec("selfgad", 1, 1.0, 600.0);
  const std::string base = ConfigHash(c, a, {"action_horizon=1"});
  CHECK(base.size() == 16);
  CHECK(ConfigHash(c, a, {"action_horizon=1"}) == base);
  CHECK(ConfigHash(c, Spec("selfgad", 1, 1.0, 601.0), {"action_horizon=1"}) != base);
  CHECK(ConfigHash(c, a, {"action_horizon=2"}) != base);
  { std::ofstream(ckpt) << "weights v2"; }
  CHECK(ConfigHash(c, a, {"action_horizon=1"}) != base);
  // The default control every run sends keeps the hashes runs had without it; a control
  // the config names counts.
  CHECK(ConfigHash(c, a, {"task_config.control=", "action_horizon=1"}) == ConfigHash(c, a, {"action_horizon=1"}));
  CHECK(ConfigHash(c, a, {"task_config.control=position", "action_horizon=1"}) !=
        ConfigHash(c, a, {"action_horizon=1"}));
  std::remove(ckpt.c_str());
  CHECK_THROWS_WITH(ConfigHash(c, a, {}), Catch::Contains(ckpt));
}

}  // namespace sgad

// ---- The episode driver under loss (memq://, a scripted simulator in the same process) ----

#include "common/messages/translate.h"

namespace sgad {
namespace {

/// An episode event of the scripted simulator "sim0" (PushT, seed 5, 3 steps).
EpisodeEvent SimEvent(EpisodeEventKind kind, int64_t seq, int64_t episode, double score, int late_chunks) {
  EpisodeEvent e;
  e.utime = NowUtime();
  e.seq = seq;
  e.kind = kind;
  e.outcome.client_id = "sim0";
  e.outcome.task = "push_t";
  e.outcome.episode_id = episode;
  e.outcome.seed = 5;
  e.outcome.steps = 3;
  e.outcome.score = score;
  e.outcome.late_chunks = late_chunks;
  return e;
}

}  // namespace

TEST_CASE("the driver acknowledges every END it takes, and a repeat of one, but no END before START",
          "[rollout]") {
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  const Channels channels;
  std::set<int64_t> seen;
  std::vector<EpisodeAck> acks;
  auto event = [&](EpisodeEventKind kind, int64_t seq) {
    PublishMessage(transport, channels.episode, SimEvent(kind, seq, 0, 0.25, 0));
  };
  SubscribeMessages<SimCommand>(transport, channels.sim_command, [&](const SimCommand& c, const MessageInfo&) {
    if (c.kind != SimCommandKind::kReset) return;
    if (seen.insert(c.seq).second) {
      event(EpisodeEventKind::kEnd, 1);  // its START was lost: this END is not taken
    } else {                             // the re-sent RESET: START again, END re-sent twice
      event(EpisodeEventKind::kStart, 0);
      event(EpisodeEventKind::kEnd, 1);
      event(EpisodeEventKind::kEnd, 1);
    }
  });
  SubscribeMessages<EpisodeAck>(transport, channels.episode_ack, [&](const EpisodeAck& a, const MessageInfo&) {
    acks.push_back(a);
  });
  EpisodeDriver driver(transport, channels);
  const std::vector<EpisodeOutcome> out =
      driver.Run({"sim0"}, {5}, {}, std::chrono::seconds(5), std::chrono::milliseconds(30), {}, {});
  transport.Handle(std::chrono::milliseconds(20));
  REQUIRE(out.size() == 1);
  CHECK(out[0].seed == 5);
  CHECK(out[0].score == 0.25);
  REQUIRE(acks.size() == 2);  // the END taken and its repeat
  for (const EpisodeAck& a : acks) {
    CHECK(a.sender == "rollout");
    CHECK(a.client_id == "sim0");
    CHECK(a.episode_id == 0);
    CHECK(a.missing_steps.empty());
  }
}


TEST_CASE("a lockstep driver runs a late episode's seed again, and gives up after its attempts",
          "[rollout]") {
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  const Channels channels;
  std::set<int64_t> resets;  // command seqs of the RESETs answered
  int late_runs = 1;         // how many first runs of the seed report late chunks
  int runs = 0;
  auto event = [&](EpisodeEventKind kind, int64_t episode, int late) {
    const int64_t seq = 2 * episode + (kind == EpisodeEventKind::kEnd ? 1 : 0);
    PublishMessage(transport, channels.episode, SimEvent(kind, seq, episode, late > 0 ? 0.5 : 0.75, late));
  };
  std::vector<int64_t> acked;  // episode ids acknowledged
  SubscribeMessages<SimCommand>(transport, channels.sim_command, [&](const SimCommand& c, const MessageInfo&) {
    if (c.kind != SimCommandKind::kReset || !resets.insert(c.seq).second) return;
    CHECK(c.seed == 5);
    const int episode = runs++;
    event(EpisodeEventKind::kStart, episode, 0);
    if (episode > 0) {  // the earlier run's START and END again, late: neither is this run's
      event(EpisodeEventKind::kStart, episode - 1, 0);
      event(EpisodeEventKind::kEnd, episode - 1, episode - 1 < late_runs ? 2 : 0);
    }
    event(EpisodeEventKind::kEnd, episode, episode < late_runs ? 2 : 0);
  });
  SubscribeMessages<EpisodeAck>(transport, channels.episode_ack, [&](const EpisodeAck& a, const MessageInfo&) {
    acked.push_back(a.episode_id);
  });
  SECTION("a late run is run again, and the punctual run is taken") {
    EpisodeDriver driver(transport, channels);
    driver.set_redo_late(3);
    const std::vector<EpisodeOutcome> out =
        driver.Run({"sim0"}, {5}, {}, std::chrono::seconds(5), std::chrono::milliseconds(30), {}, {});
    transport.Handle(std::chrono::milliseconds(20));
    REQUIRE(out.size() == 1);
    CHECK(out[0].late_chunks == 0);
    CHECK(out[0].score == 0.75);
    CHECK(out[0].episode_id == 1);
    CHECK(runs == 2);
    // The late run's END is acknowledged both times it came, the run taken once.
    CHECK(std::count(acked.begin(), acked.end(), 0) == 2);
    CHECK(std::count(acked.begin(), acked.end(), 1) == 1);
  }
  SECTION("every run late: an error after the attempts, naming the seed and the timeout") {
    late_runs = 100;
    EpisodeDriver driver(transport, channels);
    driver.set_redo_late(3);
    CHECK_THROWS_WITH(
        driver.Run({"sim0"}, {5}, {}, std::chrono::seconds(5), std::chrono::milliseconds(30), {}, {}),
        Catch::Contains("seed 5") && Catch::Contains("chunk timeout"));
    CHECK(runs == 3);
  }
  SECTION("without it (realtime clocks) a late episode is taken as it is") {
    EpisodeDriver driver(transport, channels);
    const std::vector<EpisodeOutcome> out =
        driver.Run({"sim0"}, {5}, {}, std::chrono::seconds(5), std::chrono::milliseconds(30), {}, {});
    REQUIRE(out.size() == 1);
    CHECK(out[0].late_chunks == 2);
    CHECK(runs == 1);
  }
}

TEST_CASE("an episode whose every chunk the simulator refused stops the sweep, naming the control",
          "[rollout]") {
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  const Channels channels;
  std::set<int64_t> resets;
  SubscribeMessages<SimCommand>(transport, channels.sim_command, [&](const SimCommand& c, const MessageInfo&) {
    if (c.kind != SimCommandKind::kReset || !resets.insert(c.seq).second) return;
    PublishMessage(transport, channels.episode, SimEvent(EpisodeEventKind::kStart, 0, 0, 0.0, 0));
    EpisodeEvent end = SimEvent(EpisodeEventKind::kEnd, 1, 0, 0.0, 0);
    end.outcome.chunks_refused = 3;  // e.g. a 10-D position model against 7-D delta actions
    end.outcome.held_steps = 3;
    PublishMessage(transport, channels.episode, end);
  });
  EpisodeDriver driver(transport, channels);
  CHECK_THROWS_WITH(
      driver.Run({"sim0"}, {5}, {}, std::chrono::seconds(5), std::chrono::milliseconds(30), {}, {}),
      Catch::Contains("seed 5") && Catch::Contains("refused all 3 chunks") &&
          Catch::Contains("task_config.control=position"));
}

TEST_CASE("a control in sim_overrides is checked against the task's before anything starts", "[rollout]") {
  RolloutConfig config = PushTWithoutFiles();
  config.sim_overrides = {"task_config.control=delta"};
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.sim_overrides") &&
                                          Catch::Contains("control 'delta' is not accepted") &&
                                          Catch::Contains("valid controls: position"));
  config.sim_overrides = {"task_config.control=position"};
  const std::vector<PlannedRun> runs = PlanRuns(config);
  REQUIRE(runs.size() == 1);
  // Every run first resets the control to the task's default; the config's comes after it.
  const std::vector<std::string>& o = runs[0].sim_overrides;
  const auto reset = std::find(o.begin(), o.end(), "task_config.control=");
  const auto named = std::find(o.begin(), o.end(), "task_config.control=position");
  REQUIRE(reset != o.end());
  REQUIRE(named != o.end());
  CHECK(named > reset);
}

TEST_CASE("a configuration hash keeps its value when later settings sit at their defaults",
          "[rollout]") {
  RolloutConfig config = PushTWithoutFiles();
  RunSpec spec;
  spec.sampler = SamplerConfig("selfgad", 1);
  spec.sampler.settings<SelfGadSettings>().beta = 250.0;
  const std::string hash = ConfigHash(config, spec, {"task_config.horizon=400"});
  // Pinned: committed sweeps (results/paper/) resume by this hash; a settings key added to
  // a sampler must not change it while the key holds its default.
  CHECK(hash == "a28d21381319585e");
  RunSpec adaptive = spec;
  adaptive.sampler.settings<SelfGadSettings>().beta_rule = "consistency";
  CHECK(ConfigHash(config, adaptive, {"task_config.horizon=400"}) != hash);
  RunSpec motion = spec;
  motion.sampler.settings<SelfGadSettings>().beta_rule = "motion";
  const std::string motion_hash = ConfigHash(config, motion, {"task_config.horizon=400"});
  CHECK(motion_hash != hash);
  motion.sampler.settings<SelfGadSettings>().motion_gain = 1.5;
  CHECK(ConfigHash(config, motion, {"task_config.horizon=400"}) != motion_hash);
  RunSpec squared = spec;
  squared.sampler.settings<SelfGadSettings>().squared_norm = true;
  CHECK(ConfigHash(config, squared, {"task_config.horizon=400"}) != hash);
  // An added network delay changes what the episodes see; its absence keeps the hash.
  RolloutConfig delayed = config;
  delayed.network_delay_ms = 50;
  const std::string delayed_hash = ConfigHash(delayed, spec, {"task_config.horizon=400"});
  CHECK(delayed_hash != hash);
  delayed.network_delay_ms = 100;
  CHECK(ConfigHash(delayed, spec, {"task_config.horizon=400"}) != delayed_hash);
}

TEST_CASE("an added network delay needs spawn and a udpm sim_url of its own", "[rollout]") {
  RolloutConfig config = PushTWithoutFiles();
  config.lcm.url = "udpm://239.255.76.67:7667?ttl=0";
  config.network_delay_ms = 50;
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.network_delay_ms: needs spawn"));
  config.spawn = true;
  config.checkpoint = SGAD_SOURCE_DIR "/models/pusht_strong.h5";
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.sim_url: a udpm:// URL"));
  config.sim_url = "memq://";
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.sim_url: a udpm:// URL"));
  config.sim_url = config.lcm.url;
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("must use another port than lcm.url"));
  config.sim_url = "udpm://239.255.76.67:7667";  // the same group; only the options differ
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("must use another port than lcm.url"));
  config.sim_url = "udpm://239.255.76.68:7667?ttl=0";  // another group on the same port hears both
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("must use another port than lcm.url"));
  config.sim_url = "udpm://239.255.76.68:7668?ttl=0";
  CHECK(PlanRuns(config).size() == 1);
  // One URL for everything the runner starts: publish_url would part it from them.
  config.lcm.publish_url = "udpm://239.255.76.67:7669?ttl=0";
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.lcm.publish_url"));
  config.lcm.publish_url = config.lcm.url;  // the same URL: no split
  CHECK(PlanRuns(config).size() == 1);
  config.lcm.publish_url.clear();
  config.network_delay_ms = 0;
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("rollout.sim_url: only used with network_delay_ms"));
  config.sim_url.clear();
  config.network_delay_ms = -1;
  CHECK_THROWS_WITH(PlanRuns(config), Catch::Contains("network_delay_ms"));
}

}  // namespace sgad

namespace sgad {

TEST_CASE("the planned hashes are one JSON line per configuration, as its episodes carry them",
          "[rollout]") {
  RolloutConfig config = PushTWithoutFiles();
  config.samplers = {SamplerConfig("random", 1), SamplerConfig("selfgad", 4)};
  config.samplers[1].settings<SelfGadSettings>().beta = 250.0;
  config.action_horizons = {1, 8};
  config.drift_speeds = {0.0};
  const std::vector<PlannedRun> runs = PlanRuns(config);
  REQUIRE(runs.size() == 4);
  const std::string text = PlannedHashesJson(runs);
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  REQUIRE(lines.size() == runs.size());
  CHECK(text.back() == '\n');
  std::set<std::string> hashes;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Json j = Json::parse(lines[i]);
    CHECK(j.size() == 2);
    CHECK(j.at("run").get<std::string>() == runs[i].label);
    const std::string hash = j.at("config").get<std::string>();
    CHECK(hash.size() == 16);
    CHECK(hash == ConfigHash(config, runs[i].spec, runs[i].sim_overrides));
    // The line carries the same hash as an episode of that run.
    CHECK(Json::parse(EpisodeJson(Episode(100000, 0.5), runs[i].label, runs[i].config_hash)).at("config") ==
          j.at("config"));
    hashes.insert(hash);
  }
  CHECK(Json::parse(lines[2]).at("run") == "selfgad_n4_b250_h1_d0");
  CHECK(hashes.size() == runs.size());  // h and the sampler enter the hash
  CHECK(PlannedHashesJson({}).empty());
}

}  // namespace sgad
