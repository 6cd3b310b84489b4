#include "logger/episode_log.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "common/check/check.h"
#include "logger/env_args.h"

namespace sgad {

EpisodeLog::EpisodeLog(std::string client_id, int64_t episode_id, std::string task)
    : client_id_(std::move(client_id)), episode_id_(episode_id), task_(std::move(task)) {}

void EpisodeLog::AddObservation(Observation o) {
  if (o.done && done_step_ < 0) done_step_ = o.step;
  observations_.emplace(o.step, std::move(o));  // keeps the first of a step
}

int EpisodeLog::final_step() const {
  if (ended_) return outcome_.steps;
  return done_step_;
}

std::vector<int> EpisodeLog::MissingSteps(size_t max) const {
  std::vector<int> missing;
  const int last = final_step();
  for (int step = 0; step <= last && missing.size() < max; ++step) {
    if (!observations_.count(step)) missing.push_back(step);
  }
  return missing;
}

void EpisodeLog::AddChunk(ActionChunk c) { chunks_.emplace(c.obs_seq, std::move(c)); }

void EpisodeLog::SetOutcome(const EpisodeOutcome& outcome) {
  outcome_ = outcome;
  ended_ = true;
}

bool EpisodeLog::has_final_observation() const {
  if (observations_.empty()) return false;
  const Observation& last = observations_.rbegin()->second;
  return last.done || (ended_ && last.step >= outcome_.steps);
}

RobomimicEpisode EpisodeLog::ToRobomimic() const {
  std::vector<std::pair<std::string, int>> keys;
  if (!observations_.empty()) keys = observations_.begin()->second.Keys();
  for (const auto& [step, o] : observations_) {
    SGAD_THROW_UNLESS(o.Keys() == keys, fmt::format("episode {} of '{}': observation keys change at step {}",
                                                    episode_id_, client_id_, step));
  }
  return ToRobomimic(keys);
}

RobomimicEpisode EpisodeLog::ToRobomimic(const std::vector<std::pair<std::string, int>>& keys) const {
  if (observations_.size() < 2) {
    throw std::runtime_error(fmt::format("episode {} of '{}' has {} observations; need 2",
                                         episode_id_, client_id_, observations_.size()));
  }
  std::vector<const Observation*> obs;
  for (const auto& [step, o] : observations_) obs.push_back(&o);
  const Eigen::Index n = static_cast<Eigen::Index>(obs.size()) - 1;
  const size_t dim = obs[0]->obs.size();
  // Every observation, the last one included (it only fills next_obs), must have the
  // first one's length before any row is copied.
  for (const Observation* o : obs) {
    SGAD_THROW_UNLESS(o->obs.size() == dim,
                      fmt::format("episode {} of '{}': observation at step {} has {} entries, the "
                                  "first has {}",
                                  episode_id_, client_id_, o->step, o->obs.size(), dim));
  }

  std::vector<std::pair<std::string, int>> split = keys;
  int total = 0;
  for (const auto& [name, size] : split) total += size;
  if (split.empty() || static_cast<size_t>(total) != dim) split = {{"obs", static_cast<int>(dim)}};

  RobomimicEpisode e;
  const size_t action_dim = obs[1]->action.size();
  e.actions.resize(n, static_cast<Eigen::Index>(action_dim));
  e.rewards.resize(n);
  e.dones.assign(static_cast<size_t>(n), 0);
  e.states.resize(n, static_cast<Eigen::Index>(obs[0]->state.size()));
  RowMatrix steps(n, 1), held(n, 1), delay(n, 1);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Observation& now = *obs[static_cast<size_t>(t)];
    const Observation& next = *obs[static_cast<size_t>(t) + 1];
    if (now.obs.size() != dim || next.action.size() != action_dim ||
        now.state.size() != static_cast<size_t>(e.states.cols())) {
      throw std::runtime_error(fmt::format("episode {} of '{}': sizes change at step {}",
                                           episode_id_, client_id_, next.step));
    }
    e.actions.row(t) = Eigen::Map<const Eigen::RowVectorXd>(next.action.data(), static_cast<Eigen::Index>(action_dim));
    e.rewards[t] = next.reward;
    e.dones[static_cast<size_t>(t)] = next.done || t == n - 1 ? 1 : 0;
    e.states.row(t) = Eigen::Map<const Eigen::RowVectorXd>(now.state.data(), e.states.cols());
    steps(t, 0) = now.step;
    held(t, 0) = next.held ? 1.0 : 0.0;
    delay(t, 0) = now.delay_steps;
  }
  int offset = 0;
  for (const auto& [name, size] : split) {
    RowMatrix m(n + 1, size);
    for (Eigen::Index t = 0; t <= n; ++t) {
      m.row(t) = Eigen::Map<const Eigen::RowVectorXd>(obs[static_cast<size_t>(t)]->obs.data() + offset, size);
    }
    e.obs[name] = m.topRows(n);
    e.next_obs[name] = m.bottomRows(n);
    offset += size;
  }
  e.extras["sim"]["step"] = steps;
  e.extras["sim"]["held"] = held;
  e.extras["sim"]["delay_steps"] = delay;
  if (!obs[0]->drift_offset.empty()) {
    const Eigen::Index d = static_cast<Eigen::Index>(obs[0]->drift_offset.size());
    RowMatrix off(n, d), vel(n, d);
    for (Eigen::Index t = 0; t < n; ++t) {
      const Observation& now = *obs[static_cast<size_t>(t)];
      if (now.drift_offset.size() != static_cast<size_t>(d)) continue;
      off.row(t) = Eigen::Map<const Eigen::RowVectorXd>(now.drift_offset.data(), d);
      vel.row(t) = Eigen::Map<const Eigen::RowVectorXd>(now.drift_velocity.data(), d);
    }
    e.extras["drift"]["offset"] = off;
    e.extras["drift"]["velocity"] = vel;
  }
  if (!chunks_.empty()) {
    const ActionChunk& first = chunks_.begin()->second;
    const Eigen::Index width = static_cast<Eigen::Index>(first.actions.size());
    const Eigen::Index c = static_cast<Eigen::Index>(chunks_.size());
    RowMatrix actions(c, width), meta(c, 7);
    Eigen::Index i = 0;
    for (const auto& [seq, chunk] : chunks_) {
      if (static_cast<Eigen::Index>(chunk.actions.size()) == width) {
        actions.row(i) = Eigen::Map<const Eigen::RowVectorXd>(chunk.actions.data(), width);
      } else {
        actions.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      }
      meta.row(i) << static_cast<double>(chunk.utime), static_cast<double>(chunk.obs_step),
          static_cast<double>(chunk.start_index), static_cast<double>(chunk.latency_us),
          static_cast<double>(chunk.chosen_index), static_cast<double>(chunk.candidate_distance.size()),
          static_cast<double>(chunk.sampler.action_horizon);
      ++i;
    }
    e.extras["chunks"]["actions"] = actions;
    e.extras["chunks"]["utime"] = meta.col(0);
    e.extras["chunks"]["obs_step"] = meta.col(1);
    e.extras["chunks"]["start_index"] = meta.col(2);
    e.extras["chunks"]["latency_us"] = meta.col(3);
    e.extras["chunks"]["chosen_index"] = meta.col(4);
    e.extras["chunks"]["num_candidates"] = meta.col(5);
    e.extras["chunks"]["action_horizon"] = meta.col(6);
    e.attributes["sampler"] = first.sampler.name;
    e.attributes["sampler_beta"] = first.sampler.beta;
    e.attributes["sampler_num_samples"] = static_cast<int64_t>(first.sampler.num_samples);
    e.attributes["chunk_shape"] = fmt::format("{}x{}", first.horizon, first.action_dim);
  }
  e.attributes["client_id"] = client_id_;
  e.attributes["episode_id"] = episode_id_;
  e.attributes["task"] = task_;
  EpisodeOutcome outcome = outcome_;
  if (!ended_) {
    // END never arrived: what the observations say of the outcome.
    outcome.seed = obs.front()->episode_seed;
    outcome.score = 0.0;
    for (const Observation* o : obs) {
      outcome.score = std::max(outcome.score, o->reward);
      outcome.success = outcome.success || o->success;
      outcome.held_steps += o->held ? 1 : 0;
    }
  }
  e.attributes["seed"] = outcome.seed;
  e.attributes["score"] = outcome.score;
  e.attributes["success"] = outcome.success;
  e.attributes["end_event"] = ended_;
  e.attributes["late_chunks"] = static_cast<int64_t>(outcome.late_chunks);
  e.attributes["held_steps"] = static_cast<int64_t>(outcome.held_steps);
  const int last = std::max(final_step(), obs.back()->step);
  e.attributes["missing_observations"] =
      static_cast<int64_t>(last - std::min(0, obs.front()->step) + 1 - static_cast<int>(obs.size()));
  return e;
}

std::string EpisodeLog::EnvArgs() const {
  if (!sim_config_.empty()) {
    try {
      return EnvArgsFromSimConfig(task_, sim_config_);
    } catch (const std::invalid_argument&) {
      // A config we cannot read says nothing; fall back to the observations.
    }
  }
  std::vector<double> velocity;
  if (!observations_.empty()) velocity = observations_.begin()->second.drift_velocity;
  return EnvArgsFromObservations(task_, velocity);
}

}  // namespace sgad
