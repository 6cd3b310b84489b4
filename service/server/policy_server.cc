#include "service/server/policy_server.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <stdexcept>

#include "common/stats/stats.h"
#include "model/rng.h"

namespace sgad {
namespace {

constexpr size_t kLatencyWindow = 1000;

// The name of each Rejection, in the enum's order.
constexpr const char* kRejectionNames[] = {
    "accepted", "malformed", "out of order", "stale", "unknown client", "duplicate",
    "action_horizon out of range",
};
static_assert(std::size(kRejectionNames) ==
                  static_cast<size_t>(Rejection::kBadActionHorizon) + 1,
              "one name per Rejection");

}  // namespace

const char* RejectionName(Rejection r) {
  const auto i = static_cast<size_t>(r);
  return i < std::size(kRejectionNames) ? kRejectionNames[i] : "unknown";
}

uint64_t PolicyServer::DecisionSeed(uint64_t base, int64_t episode_seed, int step) {
  return Rng::Mix(Rng::Mix(base, static_cast<uint64_t>(episode_seed)),
                  static_cast<uint64_t>(step));
}

bool PolicyServer::SelectKeys(const ObservationInput& in, const std::vector<std::string>& keys,
                              std::vector<double>* out) {
  if (in.obs_key_sizes.size() != in.obs_keys.size()) return false;
  out->clear();
  for (const std::string& key : keys) {
    size_t offset = 0;
    bool found = false;
    for (size_t i = 0; i < in.obs_keys.size(); ++i) {
      const size_t size = static_cast<size_t>(std::max(0, in.obs_key_sizes[i]));
      if (offset + size > in.obs.size()) return false;
      if (in.obs_keys[i] == key) {
        out->insert(out->end(), in.obs.begin() + static_cast<long>(offset),
                    in.obs.begin() + static_cast<long>(offset + size));
        found = true;
        break;
      }
      offset += size;
    }
    if (!found) return false;
  }
  return true;
}

PolicyServer::PolicyServer(ServerConfig config, const Policy& strong, const Policy* weak)
    : config_(std::move(config)), strong_(strong), sampler_(config_.sampler, strong, weak) {
  ValidateConfig(config_);
}

Rejection PolicyServer::Submit(const ObservationInput& in, int64_t now_utime) {
  if (!config_.clients.empty() &&
      std::find(config_.clients.begin(), config_.clients.end(), in.client_id) ==
          config_.clients.end()) {
    ++unknown_client_;
    return Rejection::kUnknownClient;
  }
  const PolicyConfig& pc = strong_.config();
  std::vector<double> selected;
  if (!in.obs_keys.empty() && !pc.obs_keys.empty()) {
    if (!SelectKeys(in, pc.obs_keys, &selected)) {
      ++malformed_;
      return Rejection::kMalformed;
    }
  }
  const std::vector<double>& obs = selected.empty() ? in.obs : selected;
  const bool finite = std::all_of(obs.begin(), obs.end(), [](double v) { return std::isfinite(v); });
  if (static_cast<int>(obs.size()) != pc.obs_dim || !finite || in.step < 0) {
    ++malformed_;
    return Rejection::kMalformed;
  }
  if (in.action_horizon < 1 || in.action_horizon > max_action_horizon()) {
    ++bad_action_horizon_;
    return Rejection::kBadActionHorizon;
  }
  if (config_.max_obs_age_s > 0 &&
      static_cast<double>(now_utime - in.utime) > config_.max_obs_age_s * 1e6) {
    ++stale_;
    return Rejection::kStale;
  }
  Client& c = clients_[in.client_id];
  if (in.seq <= c.last_seq && in.step == 0 && in.seq < c.last_seq) {
    // The simulator restarted (its sequence starts over with a new first step): a new
    // session of this client, not an old message. Its prior stays until the decisions of
    // the old session still queued are served.
    Client fresh;
    fresh.session = c.session + 1;
    fresh.state = std::move(c.state);
    fresh.state_session = c.state_session;
    fresh.state_episode = c.state_episode;
    c = std::move(fresh);
  }
  const bool new_episode = in.episode_id != c.episode_id;
  if (in.seq == c.last_seq && in.step == c.last_step && !new_episode) return Rejection::kDuplicate;
  if (in.seq <= c.last_seq || (!new_episode && in.step <= c.last_step) ||
      (new_episode && in.episode_id < c.episode_id)) {
    ++out_of_order_;
    return Rejection::kOutOfOrder;
  }
  c.last_seq = in.seq;
  if (new_episode) {
    // The prior is reset when this episode's first decision is served, so decisions of
    // the finished episode still queued are answered with theirs.
    c.episode_id = in.episode_id;
    c.history.clear();
  }
  c.last_step = in.step;
  c.history.push_back(Eigen::Map<const Eigen::VectorXd>(obs.data(), pc.obs_dim));
  while (static_cast<int>(c.history.size()) > pc.obs_horizon) c.history.pop_front();

  if (in.wants_chunk) {
    Pending p;
    p.client_id = in.client_id;
    p.episode_id = in.episode_id;
    p.episode_seed = in.episode_seed;
    p.seq = in.seq;
    p.step = in.step;
    p.action_horizon = in.action_horizon;
    p.session = c.session;
    p.arrival_utime = now_utime;
    // Pad the start of an episode with its first observation, as Diffusion Policy does.
    p.history.resize(pc.obs_dim, pc.obs_horizon);
    const int have = static_cast<int>(c.history.size());
    for (int k = 0; k < pc.obs_horizon; ++k) {
      const int i = std::max(0, have - pc.obs_horizon + k);
      p.history.col(k) = c.history[static_cast<size_t>(i)];
    }
    // Every request is answered, in order: a client's next decision needs the chunk of
    // its previous one as its prior (a replayed stream then gets the same chunks).
    queue_.push_back(std::move(p));
  }
  return Rejection::kNone;
}

std::vector<ChunkOutput> PolicyServer::Serve(int64_t now_utime) {
  std::vector<ChunkOutput> out;
  if (queue_.empty()) return out;
  // The oldest request of each client, up to max_batch of them: a client's later request
  // waits for the next batch, since its prior is this one's chunk.
  std::vector<Pending> batch;
  std::set<std::string> in_batch;
  for (auto it = queue_.begin(); it != queue_.end() && batch.size() < static_cast<size_t>(config_.max_batch);) {
    if (in_batch.insert(it->client_id).second) {
      batch.push_back(std::move(*it));
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  const size_t n = batch.size();

  std::vector<SamplerRequest> requests;
  requests.reserve(n);
  for (const Pending& p : batch) {
    Client& c = clients_.at(p.client_id);
    if (c.state_session != p.session || c.state_episode != p.episode_id) {
      // The first decision of an episode: no prior.
      c.state.Reset();
      c.state_session = p.session;
      c.state_episode = p.episode_id;
    }
    // The client executed h actions of the prior before asking (its observation says h).
    if (c.state.has_prior) c.state.executed = p.action_horizon;
    requests.push_back(SamplerRequest{
        p.history, &c.state,
        DecisionSeed(static_cast<uint64_t>(config_.seed), p.episode_seed, p.step)});
  }
  std::vector<SamplerResult> results = sampler_.Decide(requests);
  const int64_t done = now_utime + static_cast<int64_t>(results.empty() ? 0 : results[0].time_us);
  for (size_t i = 0; i < n; ++i) {
    const Pending& p = batch[i];
    Client& c = clients_.at(p.client_id);
    c.state.Accept(results[i].chunk, 0, results[i].trajectory);
    c.last_answer.reset();
    ChunkOutput o;
    o.client_id = p.client_id;
    o.episode_id = p.episode_id;
    o.obs_seq = p.seq;
    o.obs_step = p.step;
    o.start_index = strong_.config().obs_horizon - 1;
    o.action_horizon = p.action_horizon;
    o.result = std::move(results[i]);
    o.latency_us = done - p.arrival_utime;
    latencies_.push_back(o.latency_us);
    if (latencies_.size() > kLatencyWindow) latencies_.pop_front();
    ++chunks_served_;
    c.last_answer = o;
    out.push_back(std::move(o));
  }
  return out;
}

int PolicyServer::max_action_horizon() const {
  return strong_.config().horizon - strong_.config().obs_horizon + 1;
}

const ChunkOutput* PolicyServer::LastAnswer(const std::string& client_id, int64_t seq) const {
  const auto it = clients_.find(client_id);
  if (it == clients_.end() || !it->second.last_answer || it->second.last_answer->obs_seq != seq) {
    return nullptr;
  }
  return &*it->second.last_answer;
}

ServerStats PolicyServer::stats() const {
  ServerStats s;
  for (const auto& [id, c] : clients_) s.clients.push_back(id);
  s.chunks_served = chunks_served_;
  s.malformed = malformed_ + bad_action_horizon_;
  s.bad_action_horizon = bad_action_horizon_;
  s.stale = stale_;
  s.out_of_order = out_of_order_;
  s.unknown_client = unknown_client_;
  s.errors = errors_;
  const std::vector<int64_t> window(latencies_.begin(), latencies_.end());
  s.latency_p50_us = Quantile(window, 0.5);
  s.latency_p99_us = Quantile(window, 0.99);
  s.queue_depth = pending();
  return s;
}

}  // namespace sgad
