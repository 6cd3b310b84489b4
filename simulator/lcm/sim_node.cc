#include "simulator/lcm/sim_node.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include "common/check/check.h"
#include "common/messages/translate.h"
#include "common/transport/process_config.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

using Clock = std::chrono::steady_clock;

/// Seeds the action-noise stream of an episode apart from the task's own stream.
constexpr uint64_t kNoiseStream = 0x5eed0f0a0c7104e5ULL;

/// Throws ConfigError for settings of one clock given with the other.
void CheckClockSettings(const SimNodeConfig& c) {
  if (c.lockstep_delay_steps != 0 && c.clock != "lockstep") {
    throw ConfigError(fmt::format("lockstep_delay_steps {} needs clock lockstep (a realtime clock's delay is "
                                  "measured, not set)", c.lockstep_delay_steps));
  }
}

std::chrono::milliseconds Until(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
      std::max(Clock::duration::zero(), t - Clock::now()));
}

}  // namespace

SimNode::SimNode(SimNodeConfig config, Transport& transport, std::string config_yaml)
    : config_(std::move(config)), config_yaml_(std::move(config_yaml)), transport_(transport) {
  ValidateConfig(config_);
  CheckClockSettings(config_);
  for (const std::string& who : config_.end_ack_from) {
    SGAD_THROW_UNLESS(who == "rollout" || who == "logger",
                      fmt::format("end_ack_from: '{}' is not \"rollout\" or \"logger\"", who));
  }
  task_ = MakeTask(config_.task, config_.task_config);
  noise_ = std::make_unique<ActionNoise>(config_.action_noise, task_->ActionLow(),
                                         task_->ActionHigh());
  chunk_sub_ = SubscribeMessages<ActionChunk>(
      transport_, config_.channels.action_prefix + config_.client_id,
      [this](const ActionChunk& m, const MessageInfo& info) { AcceptChunk(m, info.recv_utime); },
      {}, [this](const std::string& reason, const MessageInfo&) { RefuseChunk(reason); });
  command_sub_ = SubscribeMessages<SimCommand>(
      transport_, config_.channels.sim_command, [this](const SimCommand& m, const MessageInfo&) {
        if (m.client_id != config_.client_id && m.client_id != "*") return;
        // Running a fixed number of episodes, only SHUTDOWN matters, and it acts at once;
        // in command mode commands are taken in order, and any new one ends the episode.
        if (config_.episodes > 0) {
          if (m.kind == SimCommandKind::kShutdown) stop_.store(true);
          return;
        }
        // A runner re-sends a command it saw no answer to, unchanged; take each one once.
        // A repeated RESET of the running episode means its START was lost: send it again.
        if (m.seq == last_command_seq_ && m.utime == last_command_utime_) {
          if (m.kind == SimCommandKind::kReset && start_event_ && m.seq == episode_command_seq_ &&
              m.utime == episode_command_utime_) {
            RepublishEvent(*start_event_);
          }
          return;
        }
        last_command_seq_ = m.seq;
        last_command_utime_ = m.utime;
        commands_.push_back(m);
      });
  ack_sub_ = SubscribeMessages<EpisodeAck>(
      transport_, config_.channels.episode_ack, [this](const EpisodeAck& m, const MessageInfo&) {
        if (m.client_id != config_.client_id || m.episode_id != episode_id_) return;
        if (m.missing_steps.empty()) {
          // Bounded: only the roles this node waits for are kept.
          if (std::find(config_.end_ack_from.begin(), config_.end_ack_from.end(), m.sender) !=
              config_.end_ack_from.end()) {
            acked_.insert(m.sender);
          }
          return;
        }
        for (int step : m.missing_steps) {
          if (step >= 0 && static_cast<size_t>(step) < episode_obs_.size()) fill_requests_.insert(step);
        }
      });
  PublishConfig();
}

SimNode::~SimNode() {
  transport_.Unsubscribe(chunk_sub_);
  transport_.Unsubscribe(command_sub_);
  transport_.Unsubscribe(ack_sub_);
}

void SimNode::RefuseChunk(const std::string& reason) {
  ++bad_chunks_;
  if (refusals_logged_.insert(reason).second) {
    spdlog::warn("sgad-sim {}: chunk refused: {} (counted; logged once per episode)",
                 config_.client_id, reason);
  }
}

void SimNode::AcceptChunk(const ActionChunk& m, int64_t arrival_utime) {
  const int a = task_->ActionSize();
  if (m.client_id != config_.client_id) return RefuseChunk("for client '" + m.client_id + "'");
  if (m.episode_id != episode_id_) return RefuseChunk("for another episode");
  if (m.obs_seq > last_obs_seq_) return RefuseChunk("answers an observation not sent yet");
  if (m.action_dim != a) {
    // A policy trained on another control (or task) answers every step this way: each
    // step holds at once rather than waiting out the lockstep timeout.
    if (config_.clock == "lockstep" && m.obs_seq == last_obs_seq_) refused_answer_seq_ = m.obs_seq;
    return RefuseChunk(fmt::format("action_dim {}, the task's actions have {} (control {})", m.action_dim,
                                   a, task_->Control()));
  }
  Chunk c;
  c.obs_seq = m.obs_seq;
  c.obs_step = m.obs_step;
  c.start_index = m.start_index;
  c.arrival_utime = arrival_utime;
  c.actions.resize(a, m.horizon);
  for (int k = 0; k < m.horizon; ++k) {
    for (int d = 0; d < a; ++d) c.actions(d, k) = m.action(k, d);
  }
  // A refused answer to the newest observation ends a lockstep wait at once: the step
  // holds (counted) and asks again, so a policy that cannot act on a state shows as held
  // steps and refused chunks, not as a simulator waiting out its timeout at every step.
  if (!c.actions.allFinite()) {
    if (config_.clock == "lockstep" && m.obs_seq == last_obs_seq_) refused_answer_seq_ = m.obs_seq;
    return RefuseChunk("non-finite actions");
  }
  // Lockstep executes exactly h actions of each chunk (from its index d with an emulated
  // delay d): a shorter one is refused, never run short (the step then holds and asks again).
  const int needed = config_.action_horizon + config_.lockstep_delay_steps;
  if (config_.clock == "lockstep" && m.usable() < needed) {
    if (m.obs_seq == last_obs_seq_) refused_answer_seq_ = m.obs_seq;
    return RefuseChunk(fmt::format("{} usable actions (horizon {}, start index {}) < action_horizon {}{}",
                                   m.usable(), m.horizon, m.start_index, config_.action_horizon,
                                   config_.lockstep_delay_steps > 0
                                       ? fmt::format(" + lockstep_delay_steps {}", config_.lockstep_delay_steps)
                                       : std::string()));
  }
  if (latest_ && c.obs_seq <= latest_->obs_seq) return;  // an older answer
  ++chunks_;
  if (config_.clock == "realtime" && c.obs_step < task_->StepCount()) ++late_chunks_;
  latest_ = std::move(c);
}

int64_t SimNode::rejected_messages() const {
  int64_t n = 0;
  for (SubscriptionId s : {chunk_sub_, command_sub_, ack_sub_}) {
    const SubscriptionStats st = transport_.stats(s);
    n += st.decode_errors + st.handler_errors;
  }
  return n;
}

void SimNode::RecordDelay(int step, int obs_step) {
  const int d = std::clamp(step - obs_step, 0, kMaxDelaySteps);
  delays_.push_back(d);
  episode_delay_sum_ += d;
  ++episode_delay_count_;
  episode_delay_max_ = std::max(episode_delay_max_, d);
  while (static_cast<int>(delays_.size()) > config_.delay_window) delays_.pop_front();
}

int SimNode::delay_steps() const {
  return delays_.empty() ? 0 : *std::max_element(delays_.begin(), delays_.end());
}

bool SimNode::Interrupted() const {
  return stop_.load() || (config_.episodes == 0 && !commands_.empty());
}

Eigen::VectorXd SimNode::Perturb(const Eigen::VectorXd& action) {
  return noise_->Apply(action, noise_rng_);
}

void SimNode::PublishObservation(int step, const StepResult& last, const Eigen::VectorXd* action,
                                 bool held, bool wants_chunk) {
  Observation m;
  m.utime = NowUtime();
  m.seq = obs_seq_++;
  m.client_id = config_.client_id;
  m.task = task_->Name();
  m.episode_id = episode_id_;
  m.episode_seed = episode_seed_;
  m.step = step;
  m.sim_utime = static_cast<int64_t>(std::llround(step / task_->ControlHz() * 1e6));
  const Eigen::VectorXd obs = task_->Observation();
  m.obs.assign(obs.data(), obs.data() + obs.size());
  m.history.assign(obs_window_.begin(), obs_window_.end());
  if (config_.obs_history > 0) {
    obs_window_.push_back(m.obs);
    while (static_cast<int>(obs_window_.size()) > config_.obs_history) obs_window_.pop_front();
  }
  for (const ObsKey& k : task_->ObservationKeys()) {
    m.obs_keys.push_back(k.name);
    m.obs_key_sizes.push_back(k.size);
  }
  m.reward = last.reward;
  m.success = last.success;
  m.done = task_->Done();
  m.wants_chunk = wants_chunk;
  m.action_horizon = config_.action_horizon;
  m.delay_steps = delay_steps();
  if (action) m.action.assign(action->data(), action->data() + action->size());
  m.held = held;
  const Eigen::VectorXd state = task_->State();
  m.state.assign(state.data(), state.data() + state.size());
  const DriftConfig& drift = config_.task_config.drift;
  if (drift.target != "none") {
    const Eigen::Vector2d offset = task_->DriftTargetPosition(drift.target) - drift_origin_;
    m.drift_offset = {offset.x(), offset.y()};
    m.drift_velocity = {drift.velocity_x, drift.velocity_y};
  }
  if (wants_chunk) last_obs_seq_ = m.seq;
  PublishMessage(transport_, config_.channels.observation_prefix + config_.client_id, m);
  if (static_cast<size_t>(step) == episode_obs_.size()) {
    episode_obs_.push_back(m);
  }
  last_obs_ = std::move(m);
}

void SimNode::ResendObservation() {
  if (!last_obs_) return;
  last_obs_->utime = NowUtime();
  PublishMessage(transport_, config_.channels.observation_prefix + config_.client_id, *last_obs_);
}

EpisodeEvent SimNode::PublishEvent(EpisodeEventKind kind, const EpisodeOutcome& o) {
  EpisodeEvent m;
  m.utime = NowUtime();
  m.seq = event_seq_++;
  m.kind = kind;
  m.outcome = o;
  PublishMessage(transport_, config_.channels.episode, m);
  return m;
}

void SimNode::RepublishEvent(EpisodeEvent& e) {
  e.utime = NowUtime();
  PublishMessage(transport_, config_.channels.episode, e);
}

void SimNode::ServeFills() {
  if (fill_requests_.empty()) return;
  spdlog::info("sgad-sim {}: re-publishing {} observation(s) of episode {} a logger asked for",
               config_.client_id, fill_requests_.size(), episode_id_);
  for (int step : fill_requests_) {
    Observation& o = episode_obs_[static_cast<size_t>(step)];
    SGAD_DEMAND(o.step == step);  // kept by step in PublishObservation
    o.utime = NowUtime();
    PublishMessage(transport_, config_.channels.observation_fill, o);
    ++filled_;
  }
  fill_requests_.clear();
}

void SimNode::AwaitEndAcks(EpisodeEvent& end) {
  if (config_.end_ack_from.empty()) return;
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  const auto deadline = Clock::now() + seconds(config_.end_ack_timeout_s);
  auto next_resend = Clock::now() + seconds(config_.end_resend_s);
  const auto all_acked = [&] {
    return std::all_of(config_.end_ack_from.begin(), config_.end_ack_from.end(),
                       [&](const std::string& who) { return acked_.count(who) > 0; });
  };
  // Commands that arrive meanwhile wait in the queue: only a stop ends the wait early.
  // A runner sends a client its next command only after it took the client's END, so a
  // queued command acknowledges END for the runner.
  while (!stop_.load()) {
    if (!commands_.empty()) acked_.insert("rollout");
    if (all_acked()) break;
    if (Clock::now() >= deadline) {
      ++unacked_ends_;
      std::string missing;
      for (const std::string& who : config_.end_ack_from) {
        if (!acked_.count(who)) missing += (missing.empty() ? "" : ", ") + who;
      }
      spdlog::warn("sgad-sim {}: END of episode {} not acknowledged by {} within {:g} s (counted)",
                   config_.client_id, episode_id_, missing, config_.end_ack_timeout_s);
      break;
    }
    HandleSurviving(transport_, std::min(Until(std::min(deadline, next_resend)), std::chrono::milliseconds(50)),
                    "sgad-sim " + config_.client_id, &handler_errors_);
    ServeFills();
    if (!all_acked() && Clock::now() >= next_resend) {
      RepublishEvent(end);
      next_resend = Clock::now() + seconds(config_.end_resend_s);
    }
  }
  fill_requests_.clear();
}

void SimNode::PublishConfig() {
  // The published config is the effective one: a horizon of 0 (the task's default) is
  // replaced by the horizon it resolves to, so a recorder knows how long episodes run, and
  // an empty control by the task's default, so it knows what the actions command.
  std::string yaml = config_yaml_;
  try {
    YAML::Node root = YAML::Load(config_yaml_);
    if (root.IsMap() && root["task_config"].IsMap()) {
      YAML::Node tc = root["task_config"];
      bool changed = false;
      if (tc["horizon"] && tc["horizon"].as<int>() == 0) {
        tc["horizon"] = task_->Horizon();
        changed = true;
      }
      if (!tc["control"] || tc["control"].as<std::string>() != task_->Control()) {
        tc["control"] = task_->Control();
        changed = true;
      }
      if (changed) yaml = internal::EmitYaml(root);
    }
  } catch (const YAML::Exception&) {
    // Not ours to judge: publish the text as given.
  }
  PublishProcessConfig(transport_, config_.channels.config, "sgad-sim", config_.client_id, yaml,
                       config_seq_++);
}

EpisodeOutcome SimNode::RunEpisode(int64_t seed) {
  ++episode_id_;
  latest_.reset();
  late_chunks_ = 0;
  delays_.clear();
  episode_delay_sum_ = 0;
  episode_delay_count_ = 0;
  episode_delay_max_ = 0;
  bad_chunks_ = 0;
  chunks_ = 0;
  refused_answer_seq_ = -1;
  refusals_logged_.clear();
  obs_window_.clear();
  episode_obs_.clear();
  acked_.clear();
  fill_requests_.clear();
  noise_->Reset();
  noise_rng_.seed(static_cast<uint64_t>(seed) ^ kNoiseStream);
  task_->Reset(static_cast<uint64_t>(seed));
  episode_seed_ = seed;
  const DriftConfig& drift = config_.task_config.drift;
  if (drift.target != "none") drift_origin_ = task_->DriftTargetPosition(drift.target);

  EpisodeOutcome o;
  o.client_id = config_.client_id;
  o.task = task_->Name();
  o.episode_id = episode_id_;
  o.seed = seed;
  PublishConfig();
  PublishEvent(EpisodeEventKind::kReset, o);
  start_event_ = PublishEvent(EpisodeEventKind::kStart, o);
  if (config_.clock == "lockstep") {
    RunLockstep(&o);
  } else {
    RunRealtime(&o);
  }
  o.steps = task_->StepCount();
  o.score = task_->Score();
  o.diverged = !task_->divergence().empty();
  if (o.diverged) {
    spdlog::warn("sgad-sim {}: episode {} (seed {}) ended at step {}, failed: the physics diverged ({})",
                 config_.client_id, episode_id_, seed, o.steps, task_->divergence());
  }
  o.late_chunks = late_chunks_;
  o.chunks_refused = bad_chunks_;
  o.chunks_accepted = chunks_;
  o.delay_steps_max = episode_delay_max_;
  o.delay_steps_mean = episode_delay_count_ > 0
                           ? static_cast<double>(episode_delay_sum_) / episode_delay_count_
                           : 0.0;
  EpisodeEvent end = PublishEvent(EpisodeEventKind::kEnd, o);
  AwaitEndAcks(end);
  start_event_.reset();
  return o;
}

bool SimNode::AwaitAnswer() {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(config_.chunk_timeout_s));
  const auto resend = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.resend_period_s));
  auto next_resend = Clock::now() + resend;
  auto answered = [&] { return latest_ && latest_->obs_seq == last_obs_seq_; };
  // An answer that was refused (too short for h, non-finite, or of another action size)
  // ends the wait: this step holds.
  auto refused = [&] { return refused_answer_seq_ == last_obs_seq_; };
  while (!answered() && !refused() && Clock::now() < deadline && !Interrupted()) {
    HandleSurviving(transport_, std::min(Until(std::min(deadline, next_resend)), std::chrono::milliseconds(50)),
                    "sgad-sim " + config_.client_id, &handler_errors_);
    if (!answered() && Clock::now() >= next_resend) {
      ResendObservation();
      next_resend += resend;
    }
  }
  // Lockstep: a wait that ran out chunk_timeout_s (not a refused answer, not a shutdown)
  // holds a step that an unstalled run would have acted on, so the episode would not
  // reproduce; it counts as a late chunk, which sgad-rollout does not take.
  if (!answered() && !refused() && !Interrupted()) ++late_chunks_;
  return answered();
}

void SimNode::RunLockstep(EpisodeOutcome* o) {
  if (config_.lockstep_delay_steps > 0) return RunLockstepDelayed(o);
  std::deque<Eigen::VectorXd> queue;
  StepResult last;
  PublishObservation(0, last, nullptr, false, true);
  while (!task_->Done() && !Interrupted()) {
    if (queue.empty()) {
      if (AwaitAnswer()) {
        Chunk& c = *latest_;
        if (!c.taken) RecordDelay(task_->StepCount(), c.obs_step);  // 0: it answers this step
        c.taken = true;
        SGAD_DEMAND(c.start_index + config_.action_horizon <= c.actions.cols());  // AcceptChunk
        for (int i = 0; i < config_.action_horizon; ++i) queue.push_back(c.actions.col(c.start_index + i));
      }
    }
    const bool held = queue.empty();
    Eigen::VectorXd action = held ? task_->HoldAction() : Perturb(queue.front());
    if (!held) queue.pop_front();
    if (held) ++o->held_steps;
    last = task_->Step(action);
    o->success = o->success || last.success;
    PublishObservation(task_->StepCount(), last, &action, held, queue.empty() && !task_->Done());
  }
}

StepResult SimNode::StepAligned(const Chunk* chunk, EpisodeOutcome* o, Eigen::VectorXd* action, bool* held) {
  const int t = task_->StepCount();
  *held = true;
  if (chunk) {
    const int index = chunk->start_index + (t - chunk->obs_step);
    if (index >= 0 && index < chunk->actions.cols()) {
      *action = Perturb(chunk->actions.col(index));
      *held = false;
    }
  }
  if (*held) {
    *action = task_->HoldAction();
    ++o->held_steps;
  }
  const StepResult r = task_->Step(*action);
  o->success = o->success || r.success;
  return r;
}

void SimNode::RunLockstepDelayed(EpisodeOutcome* o) {
  const int d = config_.lockstep_delay_steps;
  std::deque<Chunk> pending;     // answered, not yet in execution (oldest first)
  std::optional<Chunk> current;  // the chunk in execution
  StepResult last;
  PublishObservation(0, last, nullptr, false, true);
  bool awaiting = true;  // the last observation wants a chunk not yet awaited
  bool retry = false;    // the last wait got no answer: ask again at the next step
  int last_request = 0;
  while (!task_->Done() && !Interrupted()) {
    const int t = task_->StepCount();
    if (awaiting) {
      retry = !AwaitAnswer();
      if (!retry) pending.push_back(*latest_);
      awaiting = false;
    }
    // The answer to the observation of step s starts executing at step s + d.
    while (!pending.empty() && pending.front().obs_step + d <= t) {
      current = std::move(pending.front());
      pending.pop_front();
      RecordDelay(t, current->obs_step);
    }
    Eigen::VectorXd action;
    bool held = false;
    last = StepAligned(current ? &*current : nullptr, o, &action, &held);
    const int now_step = task_->StepCount();
    const bool wants = !task_->Done() && (retry || now_step - last_request >= config_.action_horizon);
    if (wants) {
      last_request = now_step;
      awaiting = true;
    }
    PublishObservation(now_step, last, &action, held, wants);
  }
}

void SimNode::RunRealtime(EpisodeOutcome* o) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / (task_->ControlHz() * config_.realtime_factor)));
  StepResult last;
  PublishObservation(0, last, nullptr, false, true);
  int last_request = 0;
  auto next = Clock::now();
  while (!task_->Done() && !Interrupted()) {
    next += period;
    do {
      HandleSurviving(transport_, Until(next), "sgad-sim " + config_.client_id, &handler_errors_);
    } while (Clock::now() < next && !Interrupted());
    const int t = task_->StepCount();
    if (latest_) {
      if (!latest_->taken) RecordDelay(t, latest_->obs_step);
      latest_->taken = true;
    }
    Eigen::VectorXd action;
    bool held = false;
    last = StepAligned(latest_ ? &*latest_ : nullptr, o, &action, &held);
    const int now_step = task_->StepCount();
    const bool wants = !task_->Done() && now_step - last_request >= config_.action_horizon;
    if (wants) last_request = now_step;
    PublishObservation(now_step, last, &action, held, wants);
  }
}

bool SimNode::Reconfigure(const std::vector<std::string>& overrides) {
  if (overrides.empty()) return true;
  try {
    SimNodeConfig next = WithOverrides(config_, overrides);
    CheckClockSettings(next);
    if (next.client_id != config_.client_id || next.lcm.url != config_.lcm.url ||
        next.channels.action_prefix != config_.channels.action_prefix ||
        next.channels.sim_command != config_.channels.sim_command) {
      throw ConfigError("client_id, lcm and channels cannot change while running");
    }
    std::unique_ptr<Task> task = MakeTask(next.task, next.task_config);
    noise_ = std::make_unique<ActionNoise>(next.action_noise, task->ActionLow(), task->ActionHigh());
    task_ = std::move(task);
    config_ = std::move(next);
    config_yaml_ = ConfigToYaml(config_);
    return true;
  } catch (const std::exception& e) {
    spdlog::error("sgad-sim {}: reset command refused: {}", config_.client_id, e.what());
    return false;
  }
}

std::vector<EpisodeOutcome> SimNode::Run() {
  std::vector<EpisodeOutcome> outcomes;
  if (config_.episodes > 0) {
    for (int i = 0; i < config_.episodes && !stop_.load(); ++i) {
      outcomes.push_back(RunEpisode(config_.seed + i));
    }
    return outcomes;
  }
  // Idle, the config is announced again every second: a runner that missed it (a lost
  // message) still sees this simulator come up.
  auto next_announce = Clock::now() + std::chrono::seconds(1);
  while (!stop_.load()) {
    if (commands_.empty()) {
      HandleSurviving(transport_, std::chrono::milliseconds(100), "sgad-sim " + config_.client_id, &handler_errors_);
      ServeFills();  // a logger may still ask for observations of the last episode
      if (Clock::now() >= next_announce) {
        PublishConfig();
        next_announce = Clock::now() + std::chrono::seconds(1);
      }
      continue;
    }
    const SimCommand c = commands_.front();
    commands_.pop_front();
    if (c.kind == SimCommandKind::kShutdown) break;
    if (c.kind == SimCommandKind::kReset && Reconfigure(c.overrides)) {
      episode_command_seq_ = c.seq;
      episode_command_utime_ = c.utime;
      outcomes.push_back(RunEpisode(c.seed));
    }
  }
  return outcomes;
}

}  // namespace sgad
