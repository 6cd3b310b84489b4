#include "logger/logger_node.h"

#include <algorithm>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "common/messages/translate.h"
#include "common/transport/process_config.h"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"

namespace sgad {
namespace {

/// Columns of the status table, in order.
constexpr const char* kStatusColumns =
    "utime,seq,uptime_us,num_clients,chunks_served,latency_p50_us,latency_p99_us,queue_depth,"
    "malformed,stale,out_of_order,unknown_client,errors";

}  // namespace

LoggerNode::LoggerNode(const LoggerConfig& config, Transport& transport, std::string config_yaml)
    : config_(config), transport_(transport) {
  ValidateConfig(config_);
  configs_["sgad-logger:" + config_.out] = std::move(config_yaml);
  if (!config_.lcm_log.empty()) event_log_ = std::make_unique<EventLogWriter>(config_.lcm_log);
  const Channels& ch = config_.channels;
  SubscribeOptions regex;
  regex.regex = true;

  const auto on_observation = [this](const Observation& m, const MessageInfo& info) {
    if (EpisodeLog* e = Episode(m.client_id, m.episode_id, m.task)) {
      if (m.done) done_at_.emplace(EpisodeKey{m.client_id, m.episode_id}, info.recv_utime);
      e->AddObservation(m);
    }
  };
  subscriptions_.push_back(
      SubscribeMessages<Observation>(transport_, ch.observation_prefix + ".*", on_observation, regex));
  // Observations a simulator re-publishes because this logger asked for them.
  subscriptions_.push_back(SubscribeMessages<Observation>(transport_, ch.observation_fill, on_observation));
  subscriptions_.push_back(SubscribeMessages<ActionChunk>(
      transport_, ch.action_prefix + ".*",
      [this](const ActionChunk& m, const MessageInfo&) {
        if (EpisodeLog* e = Episode(m.client_id, m.episode_id, "")) e->AddChunk(m);
      },
      regex));
  subscriptions_.push_back(SubscribeMessages<EpisodeEvent>(
      transport_, ch.episode, [this](const EpisodeEvent& m, const MessageInfo& info) {
        if (m.kind != EpisodeEventKind::kEnd) return;
        const EpisodeOutcome& o = m.outcome;
        if (written_keys_.count({o.client_id, o.episode_id})) {
          // A re-sent END of an episode written already: our acknowledgement was lost.
          PublishAck({o.client_id, o.episode_id}, {});
          return;
        }
        EpisodeLog* e = Episode(o.client_id, o.episode_id, o.task);
        if (e == nullptr) return;
        e->SetOutcome(o);
        // The first END counts: re-sent ones do not put off giving up on missing steps.
        ended_at_.emplace(EpisodeKey{o.client_id, o.episode_id}, info.recv_utime);
      }));
  subscriptions_.push_back(transport_.Subscribe<policy_status_t>(
      ch.status, [this](const policy_status_t& m, const MessageInfo&) {
        // Bounded: 1e5 rows are a day of 1 Hz heartbeats; a flood cannot grow it further.
        constexpr size_t kMaxStatusRows = 100000;
        if (status_rows_.size() >= kMaxStatusRows) return;
        status_rows_.push_back({static_cast<double>(m.utime), static_cast<double>(m.seq),
                                static_cast<double>(m.uptime_us), static_cast<double>(m.num_clients),
                                static_cast<double>(m.chunks_served),
                                static_cast<double>(m.latency_p50_us),
                                static_cast<double>(m.latency_p99_us),
                                static_cast<double>(m.queue_depth), static_cast<double>(m.malformed),
                                static_cast<double>(m.stale), static_cast<double>(m.out_of_order),
                                static_cast<double>(m.unknown_client), static_cast<double>(m.errors)});
      }));
  subscriptions_.push_back(transport_.Subscribe<process_config_t>(
      ch.config, [this](const process_config_t& m, const MessageInfo&) {
        const std::string key = m.process + ":" + m.instance_id;
        if (m.process == "sgad-sim") sim_configs_[m.instance_id] = m.yaml;
        if (configs_[key] == m.yaml) return;
        configs_[key] = m.yaml;
        if (writer_) writer_->SetDataAttribute("config:" + key, m.yaml);
      }));
  if (event_log_) {
    subscriptions_.push_back(transport_.SubscribeRaw(
        ".*",
        [this](const uint8_t* data, size_t size, const MessageInfo& info) {
          event_log_->Write(info.channel, data, size, info.recv_utime);
        },
        regex));
  }
  // Announces the logger (its instance id is its output file), so a runner can wait for
  // it to listen before starting episodes.
  PublishProcessConfig(transport_, ch.config, "sgad-logger", config_.out,
                       configs_["sgad-logger:" + config_.out], 0);
}

int64_t LoggerNode::rejected_messages() const {
  int64_t n = 0;
  for (SubscriptionId id : subscriptions_) {
    const SubscriptionStats s = transport_.stats(id);
    n += s.decode_errors + s.handler_errors;
  }
  return n;
}

LoggerNode::~LoggerNode() {
  for (SubscriptionId id : subscriptions_) transport_.Unsubscribe(id);
}

EpisodeLog* LoggerNode::Episode(const std::string& client, int64_t episode,
                                const std::string& task) {
  const EpisodeKey key{client, episode};
  if (written_keys_.count(key)) return nullptr;  // late or re-sent messages of a written episode
  auto found = open_.find(key);
  if (found == open_.end() && static_cast<int>(open_.size()) >= config_.max_open_episodes) {
    ExpireOpen();
    if (static_cast<int>(open_.size()) >= config_.max_open_episodes) {
      ++errors_;
      if (!refused_logged_) {
        refused_logged_ = true;
        spdlog::error("sgad-logger: {}: {} episodes in progress (max_open_episodes); messages of "
                      "new episodes are dropped and counted (logged once)", config_.out, open_.size());
      }
      return nullptr;
    }
  }
  active_at_[key] = NowUtime();
  std::unique_ptr<EpisodeLog>& e = open_[key];
  if (!e) {
    e = std::make_unique<EpisodeLog>(client, episode, task);
    // A simulator publishes its config as each episode starts, before its observations.
    const auto config = sim_configs_.find(client);
    if (config != sim_configs_.end()) e->SetSimConfig(config->second);
  }
  e->NameTask(task);
  return e.get();
}

void LoggerNode::ExpireOpen() {
  if (config_.open_episode_timeout_s <= 0) return;
  const int64_t now = NowUtime();
  const auto timeout_us = static_cast<int64_t>(config_.open_episode_timeout_s * 1e6);
  for (auto it = open_.begin(); it != open_.end();) {
    const auto active = active_at_.find(it->first);
    const bool idle = active == active_at_.end() || now - active->second > timeout_us;
    if (idle && !ended_at_.count(it->first)) {
      ++errors_;
      spdlog::error("sgad-logger: {}: episode {} of {} dropped: no END and no message for {:.0f} s",
                    config_.out, it->first.second, it->first.first, config_.open_episode_timeout_s);
      active_at_.erase(it->first);
      done_at_.erase(it->first);
      requested_at_.erase(it->first);
      it = open_.erase(it);
    } else {
      ++it;
    }
  }
}

RobomimicWriter& LoggerNode::Writer(const std::string& env_args) {
  if (!writer_) {
    writer_ = std::make_unique<RobomimicWriter>(config_.out, env_args);
    env_args_ = env_args;
    writer_->SetDataAttribute("status_columns", std::string(kStatusColumns));
    for (const auto& [key, yaml] : configs_) writer_->SetDataAttribute("config:" + key, yaml);
  }
  return *writer_;
}

void LoggerNode::WriteMasks() {
  std::mt19937_64 rng(static_cast<uint64_t>(config_.split_seed));
  for (const auto& [name, demos] : TrainValidSplit(writer_->DemoNames(), config_.valid_fraction, rng)) {
    writer_->WriteMask(name, demos);
  }
}

void LoggerNode::PublishAck(const EpisodeKey& key, const std::vector<int>& missing) {
  EpisodeAck a;
  a.utime = NowUtime();
  a.seq = ack_seq_++;
  a.sender = "logger";
  a.client_id = key.first;
  a.episode_id = key.second;
  a.missing_steps = missing;
  try {
    PublishMessage(transport_, config_.channels.episode_ack, a);
  } catch (const std::exception& ex) {
    ++errors_;
    spdlog::error("sgad-logger: acknowledgement of episode {} of {} not sent: {}", key.second,
                  key.first, ex.what());
  }
}

void LoggerNode::MarkWritten(const EpisodeKey& key) {
  constexpr size_t kMaxWrittenKeys = 65536;
  if (!written_keys_.insert(key).second) return;
  written_order_.push_back(key);
  if (written_order_.size() > kMaxWrittenKeys) {
    written_keys_.erase(written_order_.front());
    written_order_.pop_front();
  }
}

void LoggerNode::WriteFinished(bool shutting_down) {
  const int64_t now = NowUtime();
  const auto us = [](double s) { return static_cast<int64_t>(s * 1e6); };
  // Requests name at most this many steps (a message well under the size limits).
  constexpr size_t kMaxRequested = 4096;
  for (auto it = open_.begin(); it != open_.end();) {
    EpisodeLog& e = *it->second;
    const EpisodeKey key = it->first;
    const auto ended = ended_at_.find(key);
    const auto done = done_at_.find(key);
    const std::vector<int> missing = e.MissingSteps(kMaxRequested);
    const bool complete = e.final_step() >= 0 && missing.empty();
    bool ready = false;
    if (e.ended() && ended != ended_at_.end()) {
      // Every observation up to END's step arrived, or they were asked for long enough.
      ready = shutting_down || complete ||
              now - ended->second > std::max(us(config_.end_grace_s), us(config_.fill_timeout_s));
    } else if (e.has_done_observation() && done != done_at_.end()) {
      // END lost (or not sent): the done observation and every one before it suffice.
      ready = (complete && now - done->second > us(config_.end_timeout_s)) || shutting_down;
    }
    if (!ready) {
      if (!missing.empty()) {
        auto& last = requested_at_[key];
        if (now - last >= us(config_.fill_request_s)) {
          PublishAck(key, missing);
          last = now;
          ++fill_requests_;
        }
      }
      ++it;
      continue;
    }
    if (!complete) {
      ++gappy_;
      std::string steps;
      const std::vector<int> all = e.MissingSteps(64);
      for (int s : all) steps += (steps.empty() ? "" : ",") + std::to_string(s);
      spdlog::warn("sgad-logger: {}: episode {} of {} written with observations missing (steps {}{})",
                   config_.out, key.second, key.first, steps, all.size() == 64 ? ",..." : "");
    }
    try {
      RobomimicEpisode episode = e.ToRobomimic();
      const std::string env_args = e.EnvArgs();
      RobomimicWriter& writer = Writer(env_args);
      // data/env_args is the first episode's; an episode run otherwise says so itself.
      if (env_args != env_args_) episode.attributes["env_args"] = env_args;
      const std::string demo = writer.Append(episode);
      written_.push_back(demo);
      WriteMasks();
      spdlog::info("sgad-logger: {} <- episode {} of {} ({} observations)", demo, e.episode_id(),
                   e.client_id(), e.num_observations());
    } catch (const std::exception& ex) {
      ++errors_;
      spdlog::error("sgad-logger: {}: episode {} of {} not recorded: {}", config_.out, e.episode_id(),
                    e.client_id(), ex.what());
    }
    if (e.ended()) PublishAck(key, {});  // the simulator may stop re-sending END
    MarkWritten(key);
    ended_at_.erase(key);
    active_at_.erase(key);
    done_at_.erase(key);
    requested_at_.erase(key);
    it = open_.erase(it);
    WriteStatus();
  }
  ExpireOpen();
}

void LoggerNode::WriteStatus() {
  if (!writer_ || status_rows_.size() == status_rows_written_) return;
  RowMatrix table(static_cast<Eigen::Index>(status_rows_.size()), 13);
  for (size_t i = 0; i < status_rows_.size(); ++i) {
    table.row(static_cast<Eigen::Index>(i)) =
        Eigen::Map<const Eigen::RowVectorXd>(status_rows_[i].data(), 13);
  }
  try {
    writer_->WriteTable("status", "policy", table);
    status_rows_written_ = status_rows_.size();
  } catch (const std::exception& ex) {
    // Rewritten whole with the next episode or at exit; counted and said once per failure.
    ++errors_;
    spdlog::error("sgad-logger: {}: status table not written: {}", config_.out, ex.what());
  }
}

void LoggerNode::SpinOnce(std::chrono::milliseconds timeout) {
  try {
    transport_.Handle(timeout);
  } catch (const HandlerError& e) {
    ++errors_;
    spdlog::error("sgad-logger: {}", e.what());
  }
  WriteFinished(false);
  if (config_.announce_period_s > 0) {
    const int64_t now = NowUtime();
    if (next_announce_utime_ == 0) next_announce_utime_ = now + static_cast<int64_t>(config_.announce_period_s * 1e6);
    if (now >= next_announce_utime_) {
      // Again, for a runner that missed the first announcement (a lost message).
      PublishProcessConfig(transport_, config_.channels.config, "sgad-logger", config_.out,
                           configs_["sgad-logger:" + config_.out], 0);
      next_announce_utime_ = now + static_cast<int64_t>(config_.announce_period_s * 1e6);
    }
  }
}

void LoggerNode::Run() {
  while (!stop_.load()) SpinOnce(std::chrono::milliseconds(100));
  // Messages already received but not yet handled are part of the session: take them
  // until the channels are quiet for a moment (bounded, so a flood cannot hold us).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    int handled = 0;
    try {
      handled = transport_.Handle(std::chrono::milliseconds(200));
    } catch (const HandlerError& e) {
      ++errors_;
      spdlog::error("sgad-logger: {}", e.what());
      handled = 1;
    }
    if (handled == 0) break;
  }
  WriteFinished(true);
  WriteStatus();
  if (!open_.empty()) {
    spdlog::info("sgad-logger: {} episode(s) in progress not recorded", open_.size());
  }
}

}  // namespace sgad
