// Lockstep PushT episodes of several clients served by one PolicyServer: the episodes are
// bit-identical whatever the batch limit, since every sample takes the arithmetic of a
// batch of one and each decision is seeded from its episode and step.

#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "model/policy.h"
#include "service/server/policy_server.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

constexpr int kClients = 8;
constexpr int kActionHorizon = 4;
constexpr int64_t kNow = 1'700'000'000'000'000;

/// What a lockstep episode did: every executed action, its score and what the chunks said.
struct Episode {
  std::vector<double> actions;  // executed actions, step-major
  double score = 0.0;
  std::vector<int> batch_sizes;  // of every chunk it got
};

/// Runs one lockstep PushT episode per client (seeds 100..), all asking in rounds, with the
/// server's batch limit `max_batch`. In round r only clients with (index + r) % `stagger`
/// == 0 ask at its start; the others ask after that batch was served (stagger 1: all at once).
/// `threads` splits each batch (server.threads).
std::vector<Episode> RunEpisodes(const Policy& policy, int max_batch, int stagger, int threads) {
  ServerConfig config;
  config.sampler.name = "selfgad";
  config.seed = 11;
  config.max_obs_age_s = 0;
  config.max_batch = max_batch;
  config.threads = threads;
  PolicyServer server(config, policy);
  TaskConfig task_config;
  task_config.horizon = 48;
  struct Sim {
    std::unique_ptr<Task> task;
    int64_t seq = 0;
    int step = 0;
    bool done = false;
    Eigen::MatrixXd chunk;  // A x H, the last answer
  };
  std::vector<Sim> sims(kClients);
  std::vector<Episode> episodes(kClients);
  for (int i = 0; i < kClients; ++i) {
    sims[i].task = MakeTask("push_t", task_config);
    sims[i].task->Reset(100 + static_cast<uint64_t>(i));
  }
  const auto observe = [&](int i, bool wants) {
    Sim& s = sims[static_cast<size_t>(i)];
    ObservationInput o;
    o.client_id = "sim" + std::to_string(i);
    o.utime = kNow;
    o.seq = s.seq++;
    o.episode_id = 0;
    o.episode_seed = 100 + i;
    o.step = s.step;
    const Eigen::VectorXd obs = s.task->Observation();
    o.obs.assign(obs.data(), obs.data() + obs.size());
    o.wants_chunk = wants;
    o.action_horizon = kActionHorizon;
    REQUIRE(server.Submit(o, kNow) == Rejection::kNone);
  };
  const auto serve = [&] {
    while (server.pending() > 0) {
      for (const ChunkOutput& out : server.Serve(kNow)) {
        const int i = std::stoi(out.client_id.substr(3));
        sims[static_cast<size_t>(i)].chunk = out.result.chunk;
        episodes[static_cast<size_t>(i)].batch_sizes.push_back(out.batch_size);
        CHECK(out.batch_size <= max_batch);
      }
    }
  };
  for (int round = 0; std::any_of(sims.begin(), sims.end(), [](const Sim& s) { return !s.done; }); ++round) {
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < kClients; ++i) {
        const bool first = (i + round) % stagger == 0;
        if (!sims[static_cast<size_t>(i)].done && first == (pass == 0)) observe(i, true);
      }
      serve();
    }
    for (int i = 0; i < kClients; ++i) {
      Sim& s = sims[static_cast<size_t>(i)];
      if (s.done) continue;
      const int start = policy.config().obs_horizon - 1;
      for (int k = 0; k < kActionHorizon && !s.done; ++k) {
        const Eigen::VectorXd action = s.chunk.col(start + k);
        const StepResult r = s.task->Step(action);
        ++s.step;
        Episode& e = episodes[static_cast<size_t>(i)];
        e.actions.insert(e.actions.end(), action.data(), action.data() + action.size());
        s.done = r.done;
        // Every step is observed; the one that ends a round asks for the next chunk.
        if (!s.done && k + 1 < kActionHorizon) observe(i, false);
      }
      if (s.done) episodes[static_cast<size_t>(i)].score = s.task->Score();
    }
  }
  return episodes;
}

}  // namespace

TEST_CASE("lockstep episodes are the same with max_batch 1, 3 and 64, any arrival order and 1 or 2 threads",
          "[server][lockstep]") {
  Policy policy = Policy::Load(SGAD_SOURCE_DIR "/models/pusht_strong.h5");
  SchedulerConfig ddim = policy.config().scheduler;
  ddim.type = "ddim";
  policy.SetScheduler(ddim);
  const std::vector<Episode> one = RunEpisodes(policy, 1, 1, 1);
  for (const Episode& e : one) {
    REQUIRE(e.actions.size() >= 8 * 2);
    for (int b : e.batch_sizes) CHECK(b == 1);
  }
  struct Case {
    int max_batch, stagger, threads;
  };
  for (const Case& c : std::vector<Case>{{64, 1, 1}, {64, 1, 2}, {3, 1, 2}, {64, 2, 2}, {64, 3, 2}}) {
    const int max_batch = c.max_batch, stagger = c.stagger;
    INFO("max_batch " << max_batch << ", stagger " << stagger << ", threads " << c.threads);
    const std::vector<Episode> other = RunEpisodes(policy, max_batch, stagger, c.threads);
    REQUIRE(other.size() == one.size());
    int largest = 0;
    for (size_t i = 0; i < one.size(); ++i) {
      CHECK(other[i].actions == one[i].actions);  // bitwise
      CHECK(other[i].score == one[i].score);
      for (int b : other[i].batch_sizes) largest = std::max(largest, b);
    }
    // The batches really were shared.
    CHECK(largest > 1);
    if (stagger == 1) CHECK(largest == std::min(max_batch, kClients));
  }
}

}  // namespace sgad
