#include "service/server/policy_server.h"

#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iterator>
#include <set>
#include <stdexcept>
#include <thread>

#include "common/check/check.h"
#include "common/pool/worker_pool.h"
#include "common/stats/stats.h"
#include "model/rng.h"

namespace sgad {
namespace {

// Requests per thread below which a batch is not split: a share's wake-up must cost far
// less than its decisions.
constexpr size_t kMinShareRequests = 4;

/// Sets the calling thread's OpenMP budget (what Policy splits a batch by) for its scope.
class ThreadBudgetScope {
 public:
  explicit ThreadBudgetScope(int threads) : before_(omp_get_max_threads()) {
    omp_set_num_threads(threads);
  }
  ~ThreadBudgetScope() { omp_set_num_threads(before_); }
  ThreadBudgetScope(const ThreadBudgetScope&) = delete;
  ThreadBudgetScope& operator=(const ThreadBudgetScope&) = delete;

 private:
  const int before_;
};

constexpr size_t kLatencyWindow = 1000;
// Batch sizes kept for the status, at most (the newest).
constexpr size_t kBatchWindow = 100000;
// A client answered longer ago than this is no longer expected to ask again soon, us.
constexpr int64_t kExpectWindowUs = 1'000'000;

// The name of each Rejection, in the enum's order.
constexpr const char* kRejectionNames[] = {
    "accepted", "malformed", "out of order", "stale", "unknown client", "duplicate",
    "action_horizon out of range", "over max_clients",
};
static_assert(std::size(kRejectionNames) ==
                  static_cast<size_t>(Rejection::kOverCapacity) + 1,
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

namespace {

/// Keeps freed memory in the process for the next batch instead of returning it to the
/// kernel after each one: a batch allocates and frees the same few megabytes of network
/// activations every time, and handing them back (munmap, madvise) costs page faults and,
/// on a multi-core machine, TLB shootdowns that interrupt the other cores mid-batch.
/// Process-wide (glibc's mallopt), idempotent; the memory kept is bounded by the largest
/// batch the config admits (CheckFitsInMemory) plus these thresholds.
void RetainFreedMemory() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);   // buffers below 64 MiB come from the heap
    mallopt(M_TRIM_THRESHOLD, 256 << 20);  // the heap keeps up to 256 MiB of free top
    return true;
  }();
  (void)done;
}

}  // namespace

PolicyServer::PolicyServer(ServerConfig config, const Policy& strong, const Policy* weak)
    : config_(std::move(config)), strong_(strong), sampler_(config_.sampler, strong, weak) {
  ValidateConfig(config_);
  RetainFreedMemory();
  const int threads = config_.threads > 0
                          ? config_.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  threads_ = threads;
  if (threads > 1) pool_ = std::make_unique<WorkerPool>(threads - 1);
}

PolicyServer::~PolicyServer() = default;

std::vector<SamplerResult> PolicyServer::DecideSplit(const std::vector<SamplerRequest>& requests) {
  const size_t n = requests.size();
  const int shares = pool_ ? static_cast<int>(std::min<size_t>(static_cast<size_t>(pool_->size()),
                                                               n / kMinShareRequests))
                           : 1;
  if (shares <= 1) {
    // One share: the caller decides the whole batch with a budget of server.threads
    // threads, which the sampler and the policies split among their own pools (this
    // pool's workers sleep).
    const ThreadBudgetScope budget(threads_);
    return sampler_.Decide(requests);
  }
  // Contiguous shares in request order: each request's chunk is what a batch of one
  // gives, so the split never changes a bit. Each share runs with a budget of one thread
  // (WorkerPool), so the policy computes its columns on the share's thread.
  std::vector<std::vector<SamplerResult>> parts(static_cast<size_t>(shares));
  pool_->Run(shares, [&](int s) {
    const size_t begin = n * static_cast<size_t>(s) / static_cast<size_t>(shares);
    const size_t end = n * static_cast<size_t>(s + 1) / static_cast<size_t>(shares);
    const std::vector<SamplerRequest> share(requests.begin() + static_cast<std::ptrdiff_t>(begin),
                                            requests.begin() + static_cast<std::ptrdiff_t>(end));
    parts[static_cast<size_t>(s)] = sampler_.Decide(share);
  });
  std::vector<SamplerResult> results;
  results.reserve(n);
  for (std::vector<SamplerResult>& part : parts) {
    for (SamplerResult& r : part) results.push_back(std::move(r));
  }
  return results;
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
  const auto all_finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (static_cast<int>(obs.size()) != pc.obs_dim || !all_finite(obs) || in.step < 0) {
    ++malformed_;
    return Rejection::kMalformed;
  }
  // The history the simulator saw, when the observation carries the To - 1 steps before
  // it (fewer at the episode's start): the decision then does not depend on which
  // observations arrived. Otherwise (a sender without history) the arrivals make it.
  const int need = std::min(in.step, pc.obs_horizon - 1);
  std::vector<std::vector<double>> carried;  // the last `need` carried frames, policy keys only
  const bool use_carried = need > 0 && static_cast<int>(in.history.size()) >= need;
  if (use_carried) {
    for (size_t k = in.history.size() - static_cast<size_t>(need); k < in.history.size(); ++k) {
      std::vector<double> frame;
      if (!in.obs_keys.empty() && !pc.obs_keys.empty()) {
        ObservationInput view;
        view.obs = in.history[k];
        view.obs_keys = in.obs_keys;
        view.obs_key_sizes = in.obs_key_sizes;
        if (!SelectKeys(view, pc.obs_keys, &frame)) {
          ++malformed_;
          return Rejection::kMalformed;
        }
      } else {
        frame = in.history[k];
      }
      if (static_cast<int>(frame.size()) != pc.obs_dim || !all_finite(frame)) {
        ++malformed_;
        return Rejection::kMalformed;
      }
      carried.push_back(std::move(frame));
    }
  }
  if (in.delay_steps < 0 || in.delay_steps > kMaxDelaySteps) {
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
  auto found = clients_.find(in.client_id);
  if (found == clients_.end()) {
    if (static_cast<int>(clients_.size()) >= config_.max_clients) ExpireIdleClients(now_utime);
    if (static_cast<int>(clients_.size()) >= config_.max_clients) {
      ++over_capacity_;
      return Rejection::kOverCapacity;
    }
    found = clients_.emplace(in.client_id, Client{}).first;
  }
  Client& c = found->second;
  c.last_seen_utime = now_utime;
  if (in.seq <= c.last_seq && in.step == 0 && in.seq < c.last_seq) {
    // The simulator restarted (its sequence starts over with a new first step): a new
    // session of this client, not an old message. Its prior stays until the decisions of
    // the old session still queued are served.
    Client fresh;
    fresh.session = c.session + 1;
    fresh.queued = c.queued;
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
  last_arrival_utime_ = now_utime;
  if (new_episode) {
    // The prior is reset when this episode's first decision is served, so decisions of
    // the finished episode still queued are answered with theirs.
    c.episode_id = in.episode_id;
    c.history.clear();
  }
  c.last_step = in.step;
  c.delay_steps = in.delay_steps;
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
    p.delay_steps = in.delay_steps;
    p.session = c.session;
    p.arrival_utime = now_utime;
    // Pad the start of an episode with its first observation, as Diffusion Policy does.
    p.history.resize(pc.obs_dim, pc.obs_horizon);
    if (use_carried) {
      const int have = need + 1;  // the carried frames, then this observation
      for (int k = 0; k < pc.obs_horizon; ++k) {
        const int i = std::max(0, have - pc.obs_horizon + k);
        p.history.col(k) = i < need ? Eigen::Map<const Eigen::VectorXd>(carried[static_cast<size_t>(i)].data(), pc.obs_dim)
                                    : Eigen::Map<const Eigen::VectorXd>(obs.data(), pc.obs_dim);
      }
    } else {
      // Built from the observations that arrived: a lost one would change it.
      if (need > 0) ++history_from_arrivals_;
      const int have = static_cast<int>(c.history.size());
      for (int k = 0; k < pc.obs_horizon; ++k) {
        const int i = std::max(0, have - pc.obs_horizon + k);
        p.history.col(k) = c.history[static_cast<size_t>(i)];
      }
    }
    // Every request is answered, in order: a client's next decision needs the chunk of
    // its previous one as its prior (a replayed stream then gets the same chunks).
    queue_.push_back(std::move(p));
    if (c.awaited) c.think_us = now_utime - c.answered_utime;
    ++c.queued;
    c.awaited = false;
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
  ++batches_;
  batch_window_.push_back(static_cast<int>(n));
  if (batch_window_.size() > kBatchWindow) batch_window_.pop_front();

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
        DecisionSeed(static_cast<uint64_t>(config_.seed), p.episode_seed, p.step), p.delay_steps});
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<SamplerResult> results = DecideSplit(requests);
  const int64_t compute_us = std::max<int64_t>(
      1, std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start).count());
  const int64_t done = now_utime + compute_us;
  for (size_t i = 0; i < n; ++i) {
    const Pending& p = batch[i];
    Client& c = clients_.at(p.client_id);
    c.state.Accept(results[i].chunk, 0, results[i].trajectory);
    c.state.beta_factor = results[i].next_beta_factor;
    c.state.beta_signal = results[i].next_beta_signal;
    c.last_answer.reset();
    --c.queued;
    c.awaited = c.queued == 0;
    c.answered_utime = done;
    ChunkOutput o;
    o.client_id = p.client_id;
    o.episode_id = p.episode_id;
    o.obs_seq = p.seq;
    o.obs_step = p.step;
    o.start_index = strong_.config().obs_horizon - 1;
    o.action_horizon = p.action_horizon;
    o.result = std::move(results[i]);
    o.latency_us = done - p.arrival_utime;
    o.queue_us = now_utime - p.arrival_utime;
    o.compute_us = compute_us;
    o.batch_size = static_cast<int>(n);
    latencies_.push_back(o.latency_us);
    if (latencies_.size() > kLatencyWindow) latencies_.pop_front();
    ++chunks_served_;
    c.last_answer = o;
    out.push_back(std::move(o));
  }
  return out;
}

int PolicyServer::expected(int64_t now_utime) const {
  int n = 0;
  for (const auto& entry : clients_) {
    const Client& c = entry.second;
    if (!c.awaited) continue;
    const int64_t window = c.think_us >= 0 ? 2 * c.think_us + config_.gather_gap_us : config_.gather_max_us;
    if (now_utime - c.answered_utime < std::min(window, kExpectWindowUs)) ++n;
  }
  return n;
}

bool PolicyServer::ReadyToServe(int64_t now_utime) const {
  if (queue_.empty()) return false;
  if (now_utime >= GatherDeadline()) return true;
  int waiting = 0;  // clients with a decision queued
  for (const auto& entry : clients_) waiting += entry.second.queued > 0 ? 1 : 0;
  return waiting >= config_.max_batch || expected(now_utime) == 0;
}

int64_t PolicyServer::GatherDeadline() const {
  if (queue_.empty()) return 0;
  return std::min(queue_.front().arrival_utime + config_.gather_max_us,
                  last_arrival_utime_ + config_.gather_gap_us);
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

void PolicyServer::ExpireIdleClients(int64_t now_utime) {
  if (config_.client_idle_s <= 0) return;
  const auto idle_us = static_cast<int64_t>(config_.client_idle_s * 1e6);
  for (auto it = clients_.begin(); it != clients_.end();) {
    const bool queued = std::any_of(queue_.begin(), queue_.end(),
                                    [&](const Pending& p) { return p.client_id == it->first; });
    if (!queued && now_utime - it->second.last_seen_utime > idle_us) {
      it = clients_.erase(it);
      ++expired_clients_;
    } else {
      ++it;
    }
  }
}

ServerStats PolicyServer::stats() const {
  ServerStats s;
  for (const auto& [id, c] : clients_) {
    s.clients.push_back(id);
    s.client_delay_steps.push_back(c.delay_steps);
  }
  s.chunks_served = chunks_served_;
  s.malformed = malformed_ + bad_action_horizon_;
  s.bad_action_horizon = bad_action_horizon_;
  s.stale = stale_;
  s.out_of_order = out_of_order_;
  s.unknown_client = unknown_client_ + over_capacity_;
  s.over_capacity = over_capacity_;
  s.expired_clients = expired_clients_;
  s.history_from_arrivals = history_from_arrivals_;
  s.errors = errors_;
  const std::vector<int64_t> window(latencies_.begin(), latencies_.end());
  s.latency_p50_us = Quantile(window, 0.5);
  s.latency_p99_us = Quantile(window, 0.99);
  s.queue_depth = pending();
  s.batches = batches_;
  s.batch_sizes.batches = static_cast<int64_t>(batch_window_.size());
  if (!batch_window_.empty()) {
    const std::vector<int64_t> sizes(batch_window_.begin(), batch_window_.end());
    s.batch_sizes.p50 = static_cast<int>(Quantile(sizes, 0.5));
    s.batch_sizes.p90 = static_cast<int>(Quantile(sizes, 0.9));
    s.batch_sizes.max = *std::max_element(batch_window_.begin(), batch_window_.end());
    double sum = 0;
    for (int b : batch_window_) sum += b;
    s.batch_sizes.mean = sum / static_cast<double>(batch_window_.size());
  }
  return s;
}

}  // namespace sgad
