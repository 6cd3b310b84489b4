#include "simulator/task.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "common/check/check.h"
#include "simulator/task_catalog.h"

namespace sgad {

Task::Task(MjModelPtr model, TaskConfig config, TaskTraits traits)
    : model_(std::move(model)), config_(std::move(config)), traits_(std::move(traits)) {
  if (!model_) throw std::invalid_argument("Task: null model");
  ValidateConfig(config_);
  control_ = ResolveControl(FindTaskInfo(Name()), config_.control);  // throws naming the valid ones
  data_ = MakeData(*model_);
}

Eigen::Vector2d Task::DriftTargetPosition(const std::string& target) const {
  SGAD_THROW(Name() + ": unknown drift target '" + target + "'; " + Name() + " has none");
}

void Task::ApplyDrift(const std::string& target, double, double) {
  SGAD_THROW(Name() + ": unknown drift target '" + target + "'");
}

std::vector<std::string> Task::DriftTargets() const { return FindTaskInfo(Name()).drift_targets; }

std::vector<std::string> Task::ControlModes() const { return FindTaskInfo(Name()).controls; }

void Task::CheckConfig() const {
  const std::vector<std::string> targets = DriftTargets();
  const std::string& t = config_.drift.target;
  if (t != "none" && std::find(targets.begin(), targets.end(), t) == targets.end()) {
    std::string valid = "none";
    for (const std::string& name : targets) valid += ", " + name;
    throw std::invalid_argument("task '" + Name() + "': unknown drift target '" + t +
                                "'; valid targets: " + valid);
  }
  const double ratio = PhysicsHz() / ControlHz();
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0) {
    throw std::logic_error("task '" + Name() + "': physics rate " + std::to_string(PhysicsHz()) +
                           " Hz is not a multiple of the control rate");
  }
}

int Task::Substeps() const { return static_cast<int>(std::lround(PhysicsHz() / ControlHz())); }

int Task::ObservationSize() const {
  int n = 0;
  for (const ObsKey& k : ObservationKeys()) n += k.size;
  return n;
}

std::map<std::string, Eigen::VectorXd> Task::ObservationByKey() const {
  const Eigen::VectorXd obs = Observation();
  std::map<std::string, Eigen::VectorXd> out;
  Eigen::Index offset = 0;
  for (const ObsKey& k : ObservationKeys()) {
    out[k.name] = obs.segment(offset, k.size);
    offset += k.size;
  }
  if (offset != obs.size()) {
    throw std::logic_error("task '" + Name() + "': observation keys cover " +
                           std::to_string(offset) + " entries, observation has " +
                           std::to_string(obs.size()));
  }
  return out;
}

void Task::Reset(uint64_t seed) {
  std::mt19937_64 rng(seed);
  mj_resetData(model_.get(), data_.get());
  DoReset(rng);
  mj_forward(model_.get(), data_.get());
  ThrowOnWarnings(*data_, "task '" + Name() + "' reset");
  step_ = 0;
  reset_ = true;
  done_ = false;
  divergence_.clear();
  max_reward_ = Reward();
}

StepResult Task::Step(const Eigen::VectorXd& action) {
  if (!reset_) throw std::logic_error("task '" + Name() + "': Step() before Reset()");
  if (done_) throw std::logic_error("task '" + Name() + "': Step() after the episode ended");
  const Eigen::VectorXd low = ActionLow();
  const Eigen::VectorXd high = ActionHigh();
  if (action.size() != low.size()) {
    throw std::invalid_argument(fmt::format("task '{}': action has {} dims, expected {}", Name(),
                                            action.size(), low.size()));
  }
  if (!action.allFinite()) {
    throw std::invalid_argument("task '" + Name() + "': action has a non-finite entry");
  }
  try {
    DoControlStep(action.cwiseMax(low).cwiseMin(high));
  } catch (const SimulationWarning& e) {
    // MuJoCo has reset its data: nothing after this step means anything. The episode
    // ends, failed, keeping the score it had.
    ++step_;
    divergence_ = e.what();
    done_ = true;
    StepResult result;
    result.done = true;
    result.diverged = true;
    return result;
  }
  if (config_.drift.Active()) {
    ApplyDrift(config_.drift.target, config_.drift.velocity_x, config_.drift.velocity_y);
    mj_forward(model_.get(), data_.get());
  }
  ++step_;
  StepResult result;
  result.reward = Reward();
  result.success = Success();
  result.done = (result.success && EndsOnSuccess()) || step_ >= Horizon();
  max_reward_ = std::max(max_reward_, result.reward);
  done_ = result.done;
  return result;
}

void Task::PhysicsStep() {
  mj_step(model_.get(), data_.get());
  ThrowOnWarnings(*data_, "task '" + Name() + "' step " + std::to_string(step_));
}

Eigen::VectorXd Task::State() const {
  const Eigen::VectorXd extra = ExtraState();
  const int nq = model_->nq, nv = model_->nv, na = model_->na;
  Eigen::VectorXd s(1 + nq + nv + na + extra.size());
  s[0] = data_->time;
  s.segment(1, nq) = Eigen::Map<const Eigen::VectorXd>(data_->qpos, nq);
  s.segment(1 + nq, nv) = Eigen::Map<const Eigen::VectorXd>(data_->qvel, nv);
  if (na > 0) s.segment(1 + nq + nv, na) = Eigen::Map<const Eigen::VectorXd>(data_->act, na);
  s.tail(extra.size()) = extra;
  return s;
}

void Task::SetState(const Eigen::VectorXd& state) {
  const Eigen::Index extra = ExtraState().size();
  const int nq = model_->nq, nv = model_->nv, na = model_->na;
  const Eigen::Index expected = 1 + nq + nv + na + extra;
  if (state.size() != expected) {
    throw std::invalid_argument(fmt::format("task '{}': state has {} entries, expected {}",
                                            Name(), state.size(), expected));
  }
  data_->time = state[0];
  Eigen::Map<Eigen::VectorXd>(data_->qpos, nq) = state.segment(1, nq);
  Eigen::Map<Eigen::VectorXd>(data_->qvel, nv) = state.segment(1 + nq, nv);
  if (na > 0) Eigen::Map<Eigen::VectorXd>(data_->act, na) = state.segment(1 + nq + nv, na);
  SetExtraState(state.tail(extra));
  mj_forward(model_.get(), data_.get());
}

std::string Task::EnvArgsJson() const {
  Json kwargs = {{"control_hz", ControlHz()},
                 {"physics_hz", PhysicsHz()},
                 {"horizon", Horizon()},
                 {"control", Control()},
                 {"drift",
                  {{"target", config_.drift.target},
                   {"velocity_x", config_.drift.velocity_x},
                   {"velocity_y", config_.drift.velocity_y}}}};
  AddEnvKwargs(kwargs);
  // robomimic EnvType 2 (GYM_TYPE): the environment is not a robosuite one.
  return JsonLine(Json{{"env_name", Name()}, {"type", 2}, {"env_kwargs", kwargs}});
}

}  // namespace sgad
