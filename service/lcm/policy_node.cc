#include "service/lcm/policy_node.h"

#include "common/transport/handle_guard.h"

#include <algorithm>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/messages/translate.h"
#include "common/transport/process_config.h"

#include "sgad/policy_status_t.hpp"

namespace sgad {

PolicyNode::PolicyNode(const PolicyNodeConfig& config, Transport& transport,
                       const Policy& strong, const Policy* weak, std::string config_yaml)
    : config_(config),
      transport_(transport),
      strong_(strong),
      server_(config.server, strong, weak),
      // One thread per configured lane: with udpm each sends on a lane of its own; other
      // providers have one lane, which the threads then take in turn.
      publish_pool_(config.lcm.publish_lanes > 1
                        ? std::make_unique<WorkerPool>(config.lcm.publish_lanes - 1)
                        : nullptr),
      config_yaml_(std::move(config_yaml)) {
  const std::string prefix = config_.channels.observation_prefix;
  SubscribeOptions options;
  options.regex = true;  // one subscription for every client
  subscription_ = SubscribeMessages<Observation>(
      transport_, prefix + ".*",
      [this, prefix](const Observation& in, const MessageInfo& info) {
        Accept(in, info.channel.substr(std::min(prefix.size(), info.channel.size())));
      },
      options);
  start_utime_ = NowUtime();
  next_status_utime_ = start_utime_;
}

void PolicyNode::PublishConfig() {
  PublishProcessConfig(transport_, config_.channels.config, "sgad-policy",
                       config_.server.service_id, config_yaml_, config_seq_++);
}

PolicyNode::~PolicyNode() { transport_.Unsubscribe(subscription_); }

void PolicyNode::LogOnce(const std::string& client, const std::string& reason) {
  // Bounded: hostile client ids cannot grow the set; later new pairs are counted only.
  constexpr size_t kMaxLogged = 1024;
  if (logged_.size() >= kMaxLogged) return;
  if (logged_.emplace(client, reason).second) {
    spdlog::warn("sgad-policy: ignoring observations from '{}': {} (counted; logged once)",
                 client, reason);
  }
}

void PolicyNode::Accept(const ObservationInput& in, const std::string& channel_client) {
  if (in.client_id != channel_client) {
    ++channel_mismatch_;
    LogOnce(channel_client, "client_id '" + in.client_id + "' does not match the channel");
    return;
  }
  const Rejection r = server_.Submit(in, NowUtime());
  if (r == Rejection::kDuplicate) {
    // A retransmission (the sim did not get our answer): answer it again, unchanged.
    if (const ChunkOutput* answer = server_.LastAnswer(in.client_id, in.seq)) {
      if (!PublishMessage(transport_, config_.channels.action_prefix + answer->client_id,
                          ChunkMessage(*answer, chunk_seq_++))) {
        server_.CountError();
      }
    }
  } else if (r == Rejection::kBadActionHorizon) {
    LogOnce(in.client_id, fmt::format("{}: {} is not in 1..{} (H - To + 1 of the policy)",
                                      RejectionName(r), in.action_horizon,
                                      server_.max_action_horizon()));
  } else if (r != Rejection::kNone) {
    LogOnce(in.client_id, RejectionName(r));
  }
}

ActionChunk PolicyNode::ChunkMessage(const ChunkOutput& o, int64_t seq) const {
  ActionChunk m;
  m.utime = NowUtime();
  m.seq = seq;
  m.client_id = o.client_id;
  m.episode_id = o.episode_id;
  m.obs_seq = o.obs_seq;
  m.obs_step = o.obs_step;
  m.action_dim = static_cast<int32_t>(o.result.chunk.rows());
  m.horizon = static_cast<int32_t>(o.result.chunk.cols());
  m.start_index = o.start_index;
  m.actions.reserve(static_cast<size_t>(m.horizon) * static_cast<size_t>(m.action_dim));
  for (int k = 0; k < m.horizon; ++k) {
    for (int a = 0; a < m.action_dim; ++a) m.actions.push_back(o.result.chunk(a, k));
  }
  const SamplerConfig& sc = server_.config().sampler;
  const SamplerReport& report = server_.sampler_report();
  m.sampler.name = sc.name;
  m.sampler.scheduler = strong_.scheduler().name();
  m.sampler.inference_steps = strong_.scheduler().num_steps();
  m.sampler.num_samples = sc.num_samples;
  m.sampler.beta = report.beta * o.result.beta_factor;  // the scale this decision used
  m.sampler.ema_lambda = report.ema_lambda;
  m.sampler.decay = report.decay;
  m.sampler.action_horizon = o.action_horizon;
  // One distance per candidate (num_candidates on the wire); without a prior (an
  // episode's first decision) every distance is 0.
  m.candidate_distance = o.result.prior_distances;
  m.candidate_distance.resize(static_cast<size_t>(o.result.num_candidates), 0.0);
  m.chosen_index = o.result.chosen;
  m.latency_us = o.latency_us;
  m.compute_us = o.compute_us;
  m.queue_us = o.queue_us;
  m.batch_size = o.batch_size;
  return m;
}

int PolicyNode::PublishBatch(const std::vector<ChunkOutput>& outputs) {
  const int n = static_cast<int>(outputs.size());
  const int64_t first_seq = chunk_seq_;
  chunk_seq_ += n;
  const auto channel = [&](int i) {
    return config_.channels.action_prefix + outputs[static_cast<size_t>(i)].client_id;
  };
  // A chunk that cannot be encoded (an inconsistent message) is not sent and counts as an
  // error; the batch's other chunks still go. Logged once per process.
  const auto refused = [&](int i, const std::exception& e) {
    if (!encode_error_logged_.exchange(true)) {
      spdlog::warn("sgad-policy: the chunk for '{}' was not sent: {} (counted in errors; logged once)",
                   outputs[static_cast<size_t>(i)].client_id, e.what());
    }
  };
  if (transport_.sends_direct()) {
    std::vector<OutgoingMessage> messages;
    messages.reserve(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      try {
        messages.push_back(
            EncodeMessage(channel(i), ChunkMessage(outputs[static_cast<size_t>(i)], first_seq + i)));
      } catch (const std::invalid_argument& e) {
        refused(i, e);
      }
    }
    const int published = transport_.PublishBatch(messages);
    for (int i = published; i < n; ++i) server_.CountError();
    return published;
  }
  std::vector<char> sent(static_cast<size_t>(n), 0);
  const auto publish_run = [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      try {
        sent[static_cast<size_t>(i)] = PublishMessage(
            transport_, channel(i), ChunkMessage(outputs[static_cast<size_t>(i)], first_seq + i));
      } catch (const std::invalid_argument& e) {
        refused(i, e);
      }
    }
  };
  const int shares = publish_pool_ ? std::min(publish_pool_->size(), n) : 1;
  if (shares > 1) {
    // Contiguous runs keep each client's chunk near its place in the arrival order.
    publish_pool_->Run(shares, [&](int s) { publish_run(n * s / shares, n * (s + 1) / shares); });
  } else {
    publish_run(0, n);
  }
  int published = 0;
  for (char ok : sent) {
    if (ok) {
      ++published;
    } else {
      server_.CountError();
    }
  }
  return published;
}

int PolicyNode::SpinOnce(std::chrono::milliseconds timeout) {
  const int64_t now = NowUtime();
  const auto until_status = std::chrono::milliseconds(std::max<int64_t>(0, (next_status_utime_ - now) / 1000));
  // Undecodable bytes are counted (and logged once per reason) by the transport; a
  // handler that throws is logged with its channel, counted in `errors`, and survived.
  HandleSurviving(transport_, std::min(timeout, until_status), "sgad-policy", &handler_errors_);

  // Gather: while clients answered together are still expected, keep receiving (up to the
  // server's gather limits), so lockstep clients share one batch.
  while (server_.pending() > 0 && !server_.ReadyToServe(NowUtime())) {
    const int64_t wait_us = std::max<int64_t>(0, server_.GatherDeadline() - NowUtime());
    transport_.Handle(std::chrono::milliseconds((wait_us + 999) / 1000));
  }
  int published = 0;
  while (server_.pending() > 0) {
    published += PublishBatch(server_.Serve(NowUtime()));
    // The heartbeat keeps its period under load: checked after every batch, not only
    // once the queue is empty (which busy clients may never let happen).
    if (NowUtime() >= next_status_utime_) PublishStatus();
  }
  if (NowUtime() >= next_status_utime_) PublishStatus();
  return published;
}

void PolicyNode::Run() {
  while (!stop_.load()) SpinOnce(std::chrono::milliseconds(100));
}

ServerStats PolicyNode::stats() const {
  ServerStats s = server_.stats();
  s.malformed += transport_.stats(subscription_).decode_errors + channel_mismatch_;
  s.errors += transport_.stats(subscription_).handler_errors;
  return s;
}

void PolicyNode::PublishStatus() {
  server_.ExpireIdleClients(NowUtime());
  const ServerStats s = stats();
  policy_status_t m{};
  m.utime = NowUtime();
  m.seq = status_seq_++;
  m.service_id = config_.server.service_id;
  m.uptime_us = m.utime - start_utime_;
  m.num_clients = static_cast<int32_t>(s.clients.size());
  m.clients = s.clients;
  m.client_delay_steps.assign(s.client_delay_steps.begin(), s.client_delay_steps.end());
  m.chunks_served = s.chunks_served;
  m.latency_p50_us = s.latency_p50_us;
  m.latency_p99_us = s.latency_p99_us;
  m.queue_depth = s.queue_depth;
  m.batches = s.batches;
  m.window_batches = s.batch_sizes.batches;
  m.batch_p50 = s.batch_sizes.p50;
  m.batch_p90 = s.batch_sizes.p90;
  m.batch_max = s.batch_sizes.max;
  m.malformed = s.malformed;
  m.stale = s.stale;
  m.out_of_order = s.out_of_order;
  m.unknown_client = s.unknown_client;
  m.errors = s.errors;
  if (s.history_from_arrivals > 0 && !warned_history_) {
    warned_history_ = true;
    spdlog::warn("sgad-policy: {} decision(s) built their observation history from the observations "
                 "that arrived: the observations carried fewer than the policy's To - 1 = {} earlier "
                 "steps (set the simulators' obs_history to at least that), so a lost observation "
                 "would change them (logged once)",
                 s.history_from_arrivals, strong_.config().obs_horizon - 1);
  }
  const AuthCounts auth = transport_.stats(subscription_).auth;
  m.authenticated = transport_.authenticated();
  m.auth_missing = auth.missing;
  m.auth_bad_mac = auth.bad_mac;
  m.auth_replayed = auth.replayed;
  m.auth_too_old = auth.too_old;
  m.auth_clock_skew = auth.clock_skew;
  transport_.Publish(config_.channels.status, m);
  server_.RestartBatchWindow();
  if (m.seq % 10 == 0) PublishConfig();
  next_status_utime_ = m.utime + static_cast<int64_t>(config_.status_period_s * 1e6);
}

}  // namespace sgad
