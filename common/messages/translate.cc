#include "common/messages/translate.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "common/check/check.h"

namespace sgad {
namespace {

/// "observation_t from 'sim0'": names a message in errors.
std::string Named(const char* type, const std::string& client) {
  return fmt::format("{} for client '{}'", type, client);
}

/// Throws unless a length field equals the length of its array.
void CheckLength(const std::string& what, const char* field, int64_t value, size_t size) {
  SGAD_THROW_UNLESS(value >= 0 && static_cast<size_t>(value) == size,
                    fmt::format("{}: {} is {} but its array has {} entries", what, field, value, size));
}

/// Throws unless a counter is not negative.
void CheckCount(const std::string& what, const char* field, int64_t value) {
  SGAD_THROW_UNLESS(value >= 0, fmt::format("{}: {} is {}, must be >= 0", what, field, value));
}

void Check(const Observation& o) {
  const std::string what = Named("observation_t", o.client_id);
  SGAD_THROW_UNLESS(o.obs_keys.size() == o.obs_key_sizes.size(),
                    fmt::format("{}: {} obs_keys but {} obs_key_sizes", what, o.obs_keys.size(),
                                o.obs_key_sizes.size()));
  int64_t total = 0;
  std::set<std::string> seen;
  for (size_t i = 0; i < o.obs_keys.size(); ++i) {
    const std::string& key = o.obs_keys[i];
    SGAD_THROW_UNLESS(!key.empty(), fmt::format("{}: obs_keys[{}] is empty", what, i));
    SGAD_THROW_UNLESS(seen.insert(key).second, fmt::format("{}: obs key '{}' appears twice", what, key));
    SGAD_THROW_UNLESS(o.obs_key_sizes[i] >= 1, fmt::format("{}: obs key '{}' has size {}, must be >= 1",
                                                           what, key, o.obs_key_sizes[i]));
    total += o.obs_key_sizes[i];
  }
  SGAD_THROW_UNLESS(o.obs_keys.empty() || total == static_cast<int64_t>(o.obs.size()),
                    fmt::format("{}: obs_key_sizes add up to {} but obs_dim is {}", what, total,
                                o.obs.size()));
  for (size_t k = 0; k < o.history.size(); ++k) {
    SGAD_THROW_UNLESS(o.history[k].size() == o.obs.size(),
                      fmt::format("{}: history[{}] has {} entries but obs_dim is {}", what, k,
                                  o.history[k].size(), o.obs.size()));
  }
  SGAD_THROW_UNLESS(o.history.empty() || static_cast<int64_t>(o.history.size()) <= o.step,
                    fmt::format("{}: {} history entries at step {}", what, o.history.size(), o.step));
  SGAD_THROW_UNLESS(o.drift_offset.size() == o.drift_velocity.size(),
                    fmt::format("{}: drift_offset has {} entries, drift_velocity {}", what,
                                o.drift_offset.size(), o.drift_velocity.size()));
  CheckCount(what, "action_horizon", o.action_horizon);
  SGAD_THROW_UNLESS(o.delay_steps >= 0 && o.delay_steps <= kMaxDelaySteps,
                    fmt::format("{}: delay_steps is {}, must be in 0..{}", what, o.delay_steps,
                                kMaxDelaySteps));
}

void Check(const ActionChunk& c) {
  const std::string what = Named("action_chunk_t", c.client_id);
  SGAD_THROW_UNLESS(c.horizon >= 1, fmt::format("{}: horizon is {}, must be >= 1", what, c.horizon));
  SGAD_THROW_UNLESS(c.action_dim >= 1, fmt::format("{}: action_dim is {}, must be >= 1", what, c.action_dim));
  SGAD_THROW_UNLESS(c.actions.size() == static_cast<size_t>(c.horizon) * static_cast<size_t>(c.action_dim),
                    fmt::format("{}: {} action entries for horizon {} x action_dim {}", what,
                                c.actions.size(), c.horizon, c.action_dim));
  SGAD_THROW_UNLESS(c.start_index >= 0 && c.start_index < c.horizon,
                    fmt::format("{}: start_index {} is outside [0, {})", what, c.start_index, c.horizon));
  SGAD_THROW_UNLESS(c.chosen_index >= -1 &&
                        c.chosen_index < static_cast<int64_t>(c.candidate_distance.size()),
                    fmt::format("{}: chosen_index {} is outside [-1, {})", what, c.chosen_index,
                                c.candidate_distance.size()));
}

void Check(const EpisodeOutcome& o, const std::string& what) {
  CheckCount(what, "num_steps", o.steps);
  CheckCount(what, "late_chunks", o.late_chunks);
  CheckCount(what, "held_steps", o.held_steps);
  CheckCount(what, "chunks_accepted", o.chunks_accepted);
  CheckCount(what, "chunks_refused", o.chunks_refused);
  SGAD_THROW_UNLESS(o.delay_steps_max >= 0 && o.delay_steps_max <= kMaxDelaySteps,
                    fmt::format("{}: delay_steps_max is {}, outside [0, {}]", what, o.delay_steps_max,
                                kMaxDelaySteps));
  SGAD_THROW_UNLESS(std::isfinite(o.delay_steps_mean) && o.delay_steps_mean >= 0.0 &&
                        o.delay_steps_mean <= o.delay_steps_max,
                    fmt::format("{}: delay_steps_mean is {}, outside [0, delay_steps_max {}]", what,
                                o.delay_steps_mean, o.delay_steps_max));
}

/// Copies the fields an observation_t and an Observation share by name (either way).
template <typename From, typename To>
void CopyObservationFields(const From& f, To& t) {
  t.utime = f.utime;
  t.seq = f.seq;
  t.client_id = f.client_id;
  t.task = f.task;
  t.episode_id = f.episode_id;
  t.episode_seed = f.episode_seed;
  t.step = f.step;
  t.sim_utime = f.sim_utime;
  t.obs = f.obs;
  t.history = f.history;
  t.obs_keys = f.obs_keys;
  t.obs_key_sizes.assign(f.obs_key_sizes.begin(), f.obs_key_sizes.end());
  t.reward = f.reward;
  t.success = f.success;
  t.done = f.done;
  t.wants_chunk = f.wants_chunk;
  t.action_horizon = f.action_horizon;
  t.delay_steps = f.delay_steps;
  t.action = f.action;
  t.held = f.held;
  t.state = f.state;
  t.drift_offset = f.drift_offset;
  t.drift_velocity = f.drift_velocity;
}

/// Copies the fields an action_chunk_t and an ActionChunk share by name (either way; the
/// actions' layouts differ and are not copied).
template <typename From, typename To>
void CopyChunkFields(const From& f, To& t) {
  t.utime = f.utime;
  t.seq = f.seq;
  t.client_id = f.client_id;
  t.episode_id = f.episode_id;
  t.obs_seq = f.obs_seq;
  t.obs_step = f.obs_step;
  t.horizon = f.horizon;
  t.action_dim = f.action_dim;
  t.start_index = f.start_index;
  t.candidate_distance = f.candidate_distance;
  t.chosen_index = f.chosen_index;
  t.latency_us = f.latency_us;
  t.compute_us = f.compute_us;
  t.queue_us = f.queue_us;
  t.batch_size = f.batch_size;
}

/// Copies sampler settings (sampler_settings_t and SamplerSettings, either way).
template <typename From, typename To>
void CopySamplerFields(const From& f, To& t) {
  t.name = f.name;
  t.scheduler = f.scheduler;
  t.inference_steps = f.inference_steps;
  t.num_samples = f.num_samples;
  t.beta = f.beta;
  t.ema_lambda = f.ema_lambda;
  t.decay = f.decay;
  t.action_horizon = f.action_horizon;
}

/// Copies the fields an episode_event_t and an EpisodeOutcome share by name (either way;
/// num_steps / steps is copied by the caller).
template <typename From, typename To>
void CopyOutcomeFields(const From& f, To& t) {
  t.client_id = f.client_id;
  t.task = f.task;
  t.episode_id = f.episode_id;
  t.seed = f.seed;
  t.score = f.score;
  t.success = f.success;
  t.late_chunks = f.late_chunks;
  t.held_steps = f.held_steps;
  t.chunks_accepted = f.chunks_accepted;
  t.chunks_refused = f.chunks_refused;
  t.delay_steps_mean = f.delay_steps_mean;
  t.delay_steps_max = f.delay_steps_max;
  t.diverged = f.diverged;
}

}  // namespace

Observation FromMessage(const observation_t& m) {
  const std::string what = Named("observation_t", m.client_id);
  CheckLength(what, "obs_dim", m.obs_dim, m.obs.size());
  CheckLength(what, "num_history", m.num_history, m.history.size());
  for (size_t k = 0; k < m.history.size(); ++k) {
    CheckLength(what, fmt::format("obs_dim (history row {})", k).c_str(), m.obs_dim, m.history[k].size());
  }
  CheckLength(what, "num_obs_keys", m.num_obs_keys, m.obs_keys.size());
  CheckLength(what, "num_obs_keys", m.num_obs_keys, m.obs_key_sizes.size());
  CheckLength(what, "action_dim", m.action_dim, m.action.size());
  CheckLength(what, "state_dim", m.state_dim, m.state.size());
  CheckLength(what, "drift_dim", m.drift_dim, m.drift_offset.size());
  CheckLength(what, "drift_dim", m.drift_dim, m.drift_velocity.size());
  Observation o;
  CopyObservationFields(m, o);
  Check(o);
  return o;
}

observation_t ToMessage(const Observation& o) {
  Check(o);
  observation_t m{};
  CopyObservationFields(o, m);
  m.obs_dim = static_cast<int32_t>(o.obs.size());
  m.num_history = static_cast<int32_t>(o.history.size());
  m.num_obs_keys = static_cast<int32_t>(o.obs_keys.size());
  m.action_dim = static_cast<int32_t>(o.action.size());
  m.state_dim = static_cast<int32_t>(o.state.size());
  m.drift_dim = static_cast<int32_t>(o.drift_offset.size());
  return m;
}

SamplerSettings FromMessage(const sampler_settings_t& m) {
  SamplerSettings s;
  CopySamplerFields(m, s);
  return s;
}

sampler_settings_t ToMessage(const SamplerSettings& s) {
  sampler_settings_t m{};
  CopySamplerFields(s, m);
  return m;
}

ActionChunk FromMessage(const action_chunk_t& m) {
  const std::string what = Named("action_chunk_t", m.client_id);
  CheckLength(what, "horizon", m.horizon, m.actions.size());
  for (size_t k = 0; k < m.actions.size(); ++k) {
    CheckLength(what, fmt::format("action_dim (row {})", k).c_str(), m.action_dim, m.actions[k].size());
  }
  CheckLength(what, "num_candidates", m.num_candidates, m.candidate_distance.size());
  ActionChunk c;
  CopyChunkFields(m, c);
  c.actions.reserve(static_cast<size_t>(m.horizon) * static_cast<size_t>(std::max(0, m.action_dim)));
  for (const std::vector<double>& row : m.actions) c.actions.insert(c.actions.end(), row.begin(), row.end());
  c.sampler = FromMessage(m.sampler);
  Check(c);
  return c;
}

action_chunk_t ToMessage(const ActionChunk& c) {
  Check(c);
  action_chunk_t m{};
  CopyChunkFields(c, m);
  m.actions.resize(static_cast<size_t>(c.horizon));
  for (int k = 0; k < c.horizon; ++k) {
    const auto row = c.actions.begin() + static_cast<std::ptrdiff_t>(k) * c.action_dim;
    m.actions[static_cast<size_t>(k)].assign(row, row + c.action_dim);
  }
  m.sampler = ToMessage(c.sampler);
  m.num_candidates = static_cast<int32_t>(c.candidate_distance.size());
  return m;
}

EpisodeEvent FromMessage(const episode_event_t& m) {
  const std::string what = Named("episode_event_t", m.client_id);
  EpisodeEvent e;
  switch (m.event) {
    case episode_event_t::RESET: e.kind = EpisodeEventKind::kReset; break;
    case episode_event_t::START: e.kind = EpisodeEventKind::kStart; break;
    case episode_event_t::END: e.kind = EpisodeEventKind::kEnd; break;
    default:
      SGAD_THROW(fmt::format("{}: event {} is not RESET (0), START (1) or END (2)", what,
                                           static_cast<int>(m.event)));
  }
  e.utime = m.utime;
  e.seq = m.seq;
  EpisodeOutcome& o = e.outcome;
  CopyOutcomeFields(m, o);
  o.steps = m.num_steps;
  Check(o, what);
  return e;
}

episode_event_t ToMessage(const EpisodeEvent& e) {
  const EpisodeOutcome& o = e.outcome;
  Check(o, Named("episode_event_t", o.client_id));
  episode_event_t m{};
  m.utime = e.utime;
  m.seq = e.seq;
  CopyOutcomeFields(o, m);
  m.num_steps = o.steps;
  switch (e.kind) {
    case EpisodeEventKind::kReset: m.event = episode_event_t::RESET; break;
    case EpisodeEventKind::kStart: m.event = episode_event_t::START; break;
    case EpisodeEventKind::kEnd: m.event = episode_event_t::END; break;
  }
  return m;
}

EpisodeAck FromMessage(const episode_ack_t& m) {
  const std::string what = Named("episode_ack_t", m.client_id);
  CheckLength(what, "num_missing", m.num_missing, m.missing_steps.size());
  EpisodeAck a;
  a.utime = m.utime;
  a.seq = m.seq;
  a.sender = m.sender;
  a.client_id = m.client_id;
  a.episode_id = m.episode_id;
  a.missing_steps.assign(m.missing_steps.begin(), m.missing_steps.end());
  for (int step : a.missing_steps) {
    SGAD_THROW_UNLESS(step >= 0, fmt::format("{}: missing step {} is negative", what, step));
  }
  return a;
}

episode_ack_t ToMessage(const EpisodeAck& a) {
  const std::string what = Named("episode_ack_t", a.client_id);
  for (int step : a.missing_steps) {
    SGAD_THROW_UNLESS(step >= 0, fmt::format("{}: missing step {} is negative", what, step));
  }
  episode_ack_t m{};
  m.utime = a.utime;
  m.seq = a.seq;
  m.sender = a.sender;
  m.client_id = a.client_id;
  m.episode_id = a.episode_id;
  m.num_missing = static_cast<int32_t>(a.missing_steps.size());
  m.missing_steps.assign(a.missing_steps.begin(), a.missing_steps.end());
  return m;
}

SimCommand FromMessage(const sim_command_t& m) {
  const std::string what = Named("sim_command_t", m.client_id);
  SGAD_THROW_UNLESS(!m.client_id.empty(), what + ": client_id is empty (use \"*\" for every client)");
  CheckLength(what, "num_overrides", m.num_overrides, m.overrides.size());
  SimCommand c;
  switch (m.command) {
    case sim_command_t::RESET: c.kind = SimCommandKind::kReset; break;
    case sim_command_t::SHUTDOWN: c.kind = SimCommandKind::kShutdown; break;
    default:
      SGAD_THROW(fmt::format("{}: command {} is not RESET (0) or SHUTDOWN (1)", what,
                                           static_cast<int>(m.command)));
  }
  c.utime = m.utime;
  c.seq = m.seq;
  c.client_id = m.client_id;
  c.seed = m.seed;
  c.overrides = m.overrides;
  return c;
}

sim_command_t ToMessage(const SimCommand& c) {
  SGAD_THROW_UNLESS(!c.client_id.empty(),
                    "sim_command_t: client_id is empty (use \"*\" for every client)");
  sim_command_t m{};
  m.utime = c.utime;
  m.seq = c.seq;
  m.client_id = c.client_id;
  switch (c.kind) {
    case SimCommandKind::kReset: m.command = sim_command_t::RESET; break;
    case SimCommandKind::kShutdown: m.command = sim_command_t::SHUTDOWN; break;
  }
  m.seed = c.seed;
  m.num_overrides = static_cast<int32_t>(c.overrides.size());
  m.overrides = c.overrides;
  return m;
}

}  // namespace sgad
