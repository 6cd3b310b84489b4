#include "clients/top/top_model.h"

#include <algorithm>
#include <functional>

#include <yaml-cpp/yaml.h>

#include "common/check/check.h"

namespace sgad {
namespace {

/// Observations remembered per simulator for matching chunks to them.
constexpr size_t kRecentObservations = 64;
/// Client names kept per policy row.
constexpr size_t kClientsKept = 64;
/// Longest config value kept for display, characters.
constexpr size_t kMaxConfigValue = 64;

double Seconds(int64_t us) { return static_cast<double>(us) / 1e6; }

/// The scalar at `path` (n keys) below `node` as a short string; empty if absent or not a
/// scalar. Only const lookups: the document is never changed.
std::string ScalarAt(const YAML::Node& node, const char* const* path, size_t n) {
  if (n == 0) {
    if (!node.IsScalar()) return {};
    std::string value = node.Scalar();
    if (value.size() > kMaxConfigValue) value.resize(kMaxConfigValue);
    return value;
  }
  if (!node.IsMap()) return {};
  const YAML::Node child = node[path[0]];
  if (!child) return {};
  return ScalarAt(child, path + 1, n - 1);
}

}  // namespace

TopModel::TopModel(const TopLimits& limits) : limits_(limits) {
  SGAD_THROW_UNLESS(limits.max_policies > 0 && limits.max_simulators > 0 && limits.max_processes > 0,
                    "sgad-top: max_policies, max_simulators and max_processes must be positive");
  SGAD_THROW_UNLESS(limits.stale_after_s > 0 && limits.drop_after_s > 0,
                    "sgad-top: stale_after_s and drop_after_s must be positive");
}

void TopModel::OnStatus(const PolicyStatus& status, int64_t recv_utime) {
  auto it = policies_.find(status.service_id);
  if (it == policies_.end()) {
    if (policies_.size() >= static_cast<size_t>(limits_.max_policies)) {
      ++untracked_policy_messages_;
      return;
    }
    it = policies_.emplace(status.service_id, Policy{}).first;
  }
  Policy& p = it->second;
  if (p.heartbeats > 0) {
    if (status.seq == p.last.seq) {  // the same heartbeat again
      p.last_heard = recv_utime;
      return;
    }
    if (status.seq < p.last.seq || status.uptime_us < p.last.uptime_us) {
      p.has_previous = false;  // the service restarted: rates start over
    } else {
      p.missed += status.seq - p.last.seq - 1;
      p.previous = std::move(p.last);
      p.has_previous = true;
    }
  }
  p.last = status;
  p.client_count = static_cast<int64_t>(status.clients.size());  // the full count
  if (p.last.clients.size() > kClientsKept) p.last.clients.resize(kClientsKept);
  p.last.clients.shrink_to_fit();
  p.last_heard = recv_utime;
  ++p.heartbeats;
}

TopModel::Sim* TopModel::FindOrAddSim(const std::string& id) {
  auto it = sims_.find(id);
  if (it != sims_.end()) return &it->second;
  if (sims_.size() >= static_cast<size_t>(limits_.max_simulators)) {
    ++untracked_sim_messages_;
    return nullptr;
  }
  return &sims_.emplace(id, Sim{}).first->second;
}

void TopModel::StartEpisode(Sim* sim, int64_t episode) {
  sim->episode = episode;
  sim->step = 0;
  sim->held = sim->late = sim->chunks = 0;
  sim->delay = sim->delay_max = -1;
  sim->rtt_ms = -1;
  sim->ended = false;
  sim->last_chunk_obs_seq = -1;
}

void TopModel::OnObservation(const Observation& obs, const std::string& channel_client,
                             int64_t recv_utime) {
  if (obs.client_id != channel_client) {
    ++ignored_messages_;
    return;
  }
  auto found = sims_.find(obs.client_id);
  if (found != sims_.end() && obs.seq == found->second.last_obs_seq) {
    found->second.last_heard = recv_utime;  // a re-sent observation: alive, nothing new
    return;
  }
  Sim* sim = FindOrAddSim(obs.client_id);
  if (sim == nullptr) return;
  if (obs.seq < sim->last_obs_seq || obs.episode_id < sim->episode) {
    ++ignored_messages_;  // older than what was heard
    return;
  }
  if (obs.episode_id > sim->episode) StartEpisode(sim, obs.episode_id);
  sim->last_obs_seq = obs.seq;
  sim->last_heard = recv_utime;
  sim->task = obs.task;
  sim->seed = obs.episode_seed;
  sim->step = obs.step;
  sim->action_horizon = obs.action_horizon;
  // The delay the client measured itself (its observations carry it), once it took a
  // chunk of this episode: 0 before, as in lockstep.
  if (sim->chunks > 0 || obs.delay_steps > 0) {
    sim->delay = obs.delay_steps;
    sim->delay_max = std::max(sim->delay_max, obs.delay_steps);
  }
  if (obs.held && !sim->ended) ++sim->held;
  sim->recent_obs.emplace_back(obs.seq, recv_utime);
  while (sim->recent_obs.size() > kRecentObservations) sim->recent_obs.pop_front();
}

void TopModel::OnChunk(const ActionChunk& chunk, const std::string& channel_client,
                       int64_t recv_utime) {
  auto it = chunk.client_id == channel_client ? sims_.find(chunk.client_id) : sims_.end();
  if (it == sims_.end() || chunk.episode_id != it->second.episode) {
    ++ignored_messages_;  // another client's channel, an unknown client, another episode
    return;
  }
  Sim& sim = it->second;
  if (chunk.obs_seq <= sim.last_chunk_obs_seq) return;  // an answer heard before (re-sent)
  sim.last_chunk_obs_seq = chunk.obs_seq;
  sim.sampler = chunk.sampler.name.substr(0, kMaxConfigValue);
  // The chunk answers the observation of step obs_step; the client has meanwhile
  // published observations up to sim.step: it is late if steps ran before it arrived.
  // (The delay column is the client's own measurement, from its observations.)
  const int delay = std::max(0, sim.step - chunk.obs_step);
  if (!sim.ended) {
    ++sim.chunks;
    if (delay > 0) ++sim.late;
  }
  sim.rtt_ms = -1;
  for (auto o = sim.recent_obs.rbegin(); o != sim.recent_obs.rend(); ++o) {
    if (o->first == chunk.obs_seq) {
      sim.rtt_ms = static_cast<double>(recv_utime - o->second) / 1e3;
      break;
    }
  }
}

void TopModel::OnEpisode(const EpisodeEvent& event, int64_t recv_utime) {
  const EpisodeOutcome& o = event.outcome;
  Sim* sim = FindOrAddSim(o.client_id);
  if (sim == nullptr) return;
  if (event.seq == sim->last_event_seq) return;
  if (event.seq < sim->last_event_seq) {
    // Event numbers went back: the simulator process restarted. Start the entry over.
    *sim = Sim{};
  }
  sim->last_event_seq = event.seq;
  if (o.episode_id < sim->episode) {
    ++ignored_messages_;
    return;
  }
  sim->last_heard = recv_utime;
  if (o.episode_id > sim->episode) StartEpisode(sim, o.episode_id);
  sim->task = o.task;
  sim->seed = o.seed;
  if (event.kind != EpisodeEventKind::kEnd) return;
  if (!sim->ended) ++sim->episodes_ended;
  sim->ended = true;
  // The simulator's own counts are final; they replace what was derived here.
  sim->step = o.steps;
  sim->held = o.held_steps;
  sim->late = o.late_chunks;
  sim->chunks = o.chunks_accepted;
  sim->score = o.score;
  sim->success = o.success;
}

void TopModel::OnProcessConfig(const std::string& process, const std::string& instance,
                               const std::string& yaml, int64_t recv_utime) {
  const auto key = std::make_pair(process, instance);
  auto it = processes_.find(key);
  if (it == processes_.end()) {
    if (processes_.size() >= static_cast<size_t>(limits_.max_processes)) {
      ++ignored_messages_;
      return;
    }
    it = processes_.emplace(key, Process{}).first;
  }
  Process& p = it->second;
  p.last_heard = recv_utime;
  const size_t hash = std::hash<std::string>{}(yaml);
  if (yaml.size() == p.yaml_size && hash == p.yaml_hash) return;
  p.yaml_size = yaml.size();
  p.yaml_hash = hash;
  if (process != "sgad-sim" && process != "sgad-policy") return;
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (process == "sgad-sim") {
      const char* clock[] = {"clock"};
      const char* task[] = {"task"};
      p.clock = ScalarAt(root, clock, 1);
      p.task = ScalarAt(root, task, 1);
    } else {
      const char* sampler[] = {"server", "sampler", "name"};
      p.sampler = ScalarAt(root, sampler, 3);
    }
  } catch (...) {
    // Not a config this monitor can read: shown without the values it would give.
  }
}

void TopModel::Expire(int64_t now_utime) {
  const auto limit = static_cast<int64_t>(limits_.drop_after_s * 1e6);
  auto expired = [&](int64_t last_heard) { return now_utime - last_heard > limit; };
  for (auto it = policies_.begin(); it != policies_.end();) {
    it = expired(it->second.last_heard) ? policies_.erase(it) : std::next(it);
  }
  for (auto it = sims_.begin(); it != sims_.end();) {
    it = expired(it->second.last_heard) ? sims_.erase(it) : std::next(it);
  }
  for (auto it = processes_.begin(); it != processes_.end();) {
    it = expired(it->second.last_heard) ? processes_.erase(it) : std::next(it);
  }
}

TopSnapshot TopModel::Snapshot(int64_t now_utime) const {
  TopSnapshot s;
  s.utime = now_utime;
  s.max_policies = limits_.max_policies;
  s.max_simulators = limits_.max_simulators;
  s.untracked_policy_messages = untracked_policy_messages_;
  s.untracked_sim_messages = untracked_sim_messages_;
  s.ignored_messages = ignored_messages_;
  const double stale_s = limits_.stale_after_s;
  for (const auto& [id, p] : policies_) {
    const PolicyStatus& st = p.last;
    PolicyRow r;
    r.id = id;
    r.age_s = Seconds(now_utime - p.last_heard);
    r.stale = r.age_s > stale_s;
    r.uptime_s = Seconds(st.uptime_us);
    r.client_count = p.client_count;
    r.clients = st.clients;
    r.chunks_served = st.chunks_served;
    if (p.has_previous) {
      const double dt = Seconds(st.uptime_us - p.previous.uptime_us);
      if (dt > 0 && st.chunks_served >= p.previous.chunks_served) {
        r.chunk_rate = static_cast<double>(st.chunks_served - p.previous.chunks_served) / dt;
      }
      if (dt > 0 && st.batches >= p.previous.batches) {
        r.batch_rate = static_cast<double>(st.batches - p.previous.batches) / dt;
      }
    }
    r.latency_p50_ms = static_cast<double>(st.latency_p50_us) / 1e3;
    r.latency_p99_ms = static_cast<double>(st.latency_p99_us) / 1e3;
    r.queue_depth = st.queue_depth;
    r.batches = st.batches;
    r.batch_p50 = st.batch_p50;
    r.batch_p90 = st.batch_p90;
    r.batch_max = st.batch_max;
    r.rejections = {{"malformed", st.malformed},
                    {"stale", st.stale},
                    {"out_of_order", st.out_of_order},
                    {"unknown_client", st.unknown_client},
                    {"errors", st.errors}};
    r.authenticated = st.authenticated;
    r.auth_rejections = {{"missing", st.auth_missing},
                         {"bad_mac", st.auth_bad_mac},
                         {"replayed", st.auth_replayed},
                         {"too_old", st.auth_too_old},
                         {"clock_skew", st.auth_clock_skew}};
    r.heartbeats = p.heartbeats;
    r.missed_heartbeats = p.missed;
    const auto config = processes_.find({"sgad-policy", id});
    if (config != processes_.end()) r.sampler = config->second.sampler;
    s.policies.push_back(std::move(r));
  }
  for (const auto& [id, sim] : sims_) {
    SimRow r;
    r.id = id;
    r.age_s = Seconds(now_utime - sim.last_heard);
    r.stale = r.age_s > stale_s;
    r.state = r.stale ? "stale" : sim.ended ? "end" : "run";
    r.task = sim.task;
    const auto config = processes_.find({"sgad-sim", id});
    if (config != processes_.end()) {
      r.clock = config->second.clock;
      if (r.task.empty()) r.task = config->second.task;
    }
    r.sampler = sim.sampler;
    r.episode = sim.episode;
    r.seed = sim.seed;
    r.step = sim.step;
    r.action_horizon = sim.action_horizon;
    r.held = sim.held;
    r.late = sim.late;
    r.chunks = sim.chunks;
    r.delay = sim.delay;
    r.delay_max = sim.delay_max;
    r.rtt_ms = sim.rtt_ms;
    r.ended = sim.ended;
    r.score = sim.score;
    r.success = sim.success;
    r.episodes_ended = sim.episodes_ended;
    s.simulators.push_back(std::move(r));
  }
  for (const auto& [key, p] : processes_) {
    if (key.first == "sgad-sim" || key.first == "sgad-policy") continue;
    s.others.push_back({key.first, key.second, Seconds(now_utime - p.last_heard)});
  }
  return s;
}

}  // namespace sgad
