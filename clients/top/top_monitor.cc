#include "clients/top/top_monitor.h"

#include <algorithm>
#include <string>

#include "common/messages/translate.h"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"

namespace sgad {
namespace {

PolicyStatus FromStatus(const policy_status_t& m) {
  PolicyStatus s;
  s.utime = m.utime;
  s.seq = m.seq;
  s.service_id = m.service_id;
  s.uptime_us = m.uptime_us;
  s.clients = m.clients;
  s.chunks_served = m.chunks_served;
  s.latency_p50_us = m.latency_p50_us;
  s.latency_p99_us = m.latency_p99_us;
  s.queue_depth = m.queue_depth;
  s.batches = m.batches;
  s.window_batches = m.window_batches;
  s.batch_p50 = m.batch_p50;
  s.batch_p90 = m.batch_p90;
  s.batch_max = m.batch_max;
  s.malformed = m.malformed;
  s.stale = m.stale;
  s.out_of_order = m.out_of_order;
  s.unknown_client = m.unknown_client;
  s.errors = m.errors;
  s.authenticated = m.authenticated;
  s.auth_missing = m.auth_missing;
  s.auth_bad_mac = m.auth_bad_mac;
  s.auth_replayed = m.auth_replayed;
  s.auth_too_old = m.auth_too_old;
  s.auth_clock_skew = m.auth_clock_skew;
  return s;
}

/// The client id a channel names: the channel without `prefix`.
std::string Suffix(const std::string& channel, const std::string& prefix) {
  return channel.substr(std::min(prefix.size(), channel.size()));
}

}  // namespace

TopLimits LimitsOf(const TopConfig& config) {
  TopLimits l;
  l.stale_after_s = config.stale_after_s;
  l.drop_after_s = config.drop_after_s;
  l.max_policies = config.max_policies;
  l.max_simulators = config.max_simulators;
  l.max_processes = config.max_processes;
  return l;
}

TopMonitor::TopMonitor(const TopConfig& config, Transport& transport)
    : config_(config), transport_(transport), model_(LimitsOf(config)) {
  const Channels& ch = config_.channels;
  SubscribeOptions regex;
  regex.regex = true;  // one subscription for every client
  subscriptions_.push_back(transport_.Subscribe<policy_status_t>(
      ch.status, [this](const policy_status_t& m, const MessageInfo& info) {
        model_.OnStatus(FromStatus(m), info.recv_utime);
      }));
  const std::string obs_prefix = ch.observation_prefix;
  subscriptions_.push_back(SubscribeMessages<Observation>(
      transport_, obs_prefix + ".*",
      [this, obs_prefix](const Observation& o, const MessageInfo& info) {
        model_.OnObservation(o, Suffix(info.channel, obs_prefix), info.recv_utime);
      },
      regex));
  const std::string act_prefix = ch.action_prefix;
  subscriptions_.push_back(SubscribeMessages<ActionChunk>(
      transport_, act_prefix + ".*",
      [this, act_prefix](const ActionChunk& c, const MessageInfo& info) {
        model_.OnChunk(c, Suffix(info.channel, act_prefix), info.recv_utime);
      },
      regex));
  subscriptions_.push_back(SubscribeMessages<EpisodeEvent>(
      transport_, ch.episode,
      [this](const EpisodeEvent& e, const MessageInfo& info) { model_.OnEpisode(e, info.recv_utime); }));
  subscriptions_.push_back(transport_.Subscribe<process_config_t>(
      ch.config, [this](const process_config_t& m, const MessageInfo& info) {
        model_.OnProcessConfig(m.process, m.instance_id, m.yaml, info.recv_utime);
      }));
}

TopMonitor::~TopMonitor() {
  for (SubscriptionId id : subscriptions_) transport_.Unsubscribe(id);
}

int TopMonitor::Poll(std::chrono::milliseconds timeout) {
  return HandleSurviving(transport_, timeout, "sgad-top", &handler_errors_);
}

TopSnapshot TopMonitor::Snapshot(int64_t now_utime) {
  model_.Expire(now_utime);
  TopSnapshot s = model_.Snapshot(now_utime);
  s.url = transport_.url();
  s.authenticated = transport_.authenticated();
  for (SubscriptionId id : subscriptions_) {
    const SubscriptionStats st = transport_.stats(id);
    s.received += st.received;
    s.decode_errors += st.decode_errors;
    s.handler_errors += st.handler_errors;
  }
  s.auth_dropped = transport_.auth_rejections().total();
  return s;
}

}  // namespace sgad
