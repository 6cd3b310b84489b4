#pragma once

// The task interface every simulated environment implements (PushT, ...), in the shape
// the robomimic datasets and the LCM simulator process need: seeded resets, named
// observation keys, bounded actions, reward/score/success, horizon and control rate,
// drift targets, and the flattened MuJoCo state.

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "simulator/task_config.h"
#include "common/json/json.h"
#include "simulator/mujoco_model.h"
#include "simulator/perturbation.h"

namespace sgad {

/// One named slice of the observation vector.
struct ObsKey {
  std::string name;  ///< robomimic obs key, e.g. "agent_pos"
  int size = 0;      ///< number of consecutive entries of the observation vector
};

/// What one control step produced.
struct StepResult {
  double reward = 0.0;   ///< the task's reward after the step
  bool success = false;  ///< the task's success test after the step
  bool done = false;     ///< episode over: success where the task ends on it, or horizon reached
  /// The physics diverged during this step (MuJoCo warned, e.g. of an unstable
  /// acceleration, and reset its data): the episode ends here, failed, with the score it
  /// had before this step (Task::divergence() says what MuJoCo reported).
  bool diverged = false;
};

/// What identifies a task and sets its clock: fixed per task type. Plain data.
struct TaskTraits {
  std::string name;        ///< registry name, e.g. "push_t"
  double control_hz = 0.0;  ///< control steps per second (Hz)
  int horizon = 0;          ///< default control steps per episode (DefaultHorizon())
};

/// A simulated task over one MuJoCo model. Lifecycle: construct, Reset(seed), then
/// Step() until StepResult::done. Instances are independent; one instance is not
/// thread-safe (use one per thread).
class Task {
 public:
  virtual ~Task() = default;
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  /// Registry name of the task, e.g. "push_t".
  const std::string& Name() const { return traits_.name; }
  /// Control steps per second (Hz).
  double ControlHz() const { return traits_.control_hz; }
  /// Physics steps per second (Hz), from the model's timestep.
  double PhysicsHz() const { return 1.0 / model_->opt.timestep; }
  /// Physics steps per control step.
  int Substeps() const;
  /// The action forms this task accepts as TaskConfig::control ("delta", "position");
  /// the first is its default. They are the task catalog's (simulator/task_catalog.h).
  std::vector<std::string> ControlModes() const;
  /// The action form in use: TaskConfig::control, or the first of ControlModes(); resolved
  /// once at construction (the control step reads it every step).
  const std::string& Control() const { return control_; }
  /// Control steps per episode (the configured horizon, or DefaultHorizon()).
  int Horizon() const { return config_.horizon > 0 ? config_.horizon : DefaultHorizon(); }

  /// Named slices of Observation(), in order.
  virtual std::vector<ObsKey> ObservationKeys() const = 0;
  /// Total observation size (sum of the key sizes).
  int ObservationSize() const;
  /// The current observation vector, in the task's units.
  virtual Eigen::VectorXd Observation() const = 0;
  /// The current observation split by key.
  std::map<std::string, Eigen::VectorXd> ObservationByKey() const;

  /// Lower action bounds; actions are clipped into [ActionLow, ActionHigh].
  virtual Eigen::VectorXd ActionLow() const = 0;
  /// Upper action bounds.
  virtual Eigen::VectorXd ActionHigh() const = 0;
  /// Action dimension.
  int ActionSize() const { return static_cast<int>(ActionLow().size()); }
  /// An action that keeps the robot where it is (safe to send when no policy answer
  /// is available).
  virtual Eigen::VectorXd HoldAction() const = 0;

  /// Starts an episode from `seed`: all randomness of the initial state comes from a
  /// std::mt19937_64 seeded with it, so equal seeds give equal episodes.
  void Reset(uint64_t seed);
  /// Applies one action (clipped to the bounds) for one control step, then the drift.
  /// Throws std::invalid_argument on a wrong size or a non-finite entry, and
  /// std::logic_error if called before Reset() or after the episode ended. A step whose
  /// physics diverges (any action can drive a contact-rich model unstable) does not
  /// throw: it ends the episode, failed (StepResult::diverged).
  StepResult Step(const Eigen::VectorXd& action);
  /// What MuJoCo reported when the episode's physics diverged; empty if it did not.
  const std::string& divergence() const { return divergence_; }

  /// The reward of the current state.
  virtual double Reward() const = 0;
  /// The episode score so far, as the references report it (default: the max reward).
  virtual double Score() const { return max_reward_; }
  /// Whether the current state passes the task's success test.
  virtual bool Success() const = 0;
  /// Whether the episode ends as soon as Success() holds (PushT does).
  virtual bool EndsOnSuccess() const { return true; }
  /// Number of sub-tasks a staged task counts (its metric p_k is the share of episodes
  /// completing at least k of them, k = 1..NumStages()); 0 for a task without stages.
  virtual int NumStages() const { return 0; }
  /// Sub-tasks completed so far in this episode (0 for a task without stages).
  virtual int StagesCompleted() const { return 0; }
  /// Control steps taken since Reset().
  int StepCount() const { return step_; }
  /// True once the episode is over.
  bool Done() const { return done_; }

  /// Names accepted as TaskConfig::drift.target (besides "none"); the first is the
  /// task's default drift target. They are the task catalog's (simulator/task_catalog.h).
  std::vector<std::string> DriftTargets() const;
  /// Current (x, y) of a drift target, in the task's length units. The default, for a
  /// task without drift targets, throws std::invalid_argument naming `target`.
  virtual Eigen::Vector2d DriftTargetPosition(const std::string& target) const;
  /// The configuration this task was built with.
  const TaskConfig& config() const { return config_; }

  /// Flattened simulator state: [time, qpos, qvel, act, task extras] (robomimic `states`).
  Eigen::VectorXd State() const;
  /// Restores a State() vector (same task and config); recomputes derived quantities.
  /// Throws std::invalid_argument on a wrong size.
  void SetState(const Eigen::VectorXd& state);

  /// robomimic `env_args` JSON: {"env_name", "type", "env_kwargs": {...}}, with the
  /// control and physics rates, the effective horizon, the drift and the task's own
  /// constants (EnvKwargs()).
  std::string EnvArgsJson() const;

  /// The model (read-only view, owned by this task).
  const mjModel& model() const { return *model_; }
  /// The simulation data (read-only view, owned by this task).
  const mjData& data() const { return *data_; }

 protected:
  /// Takes ownership of the compiled model; `traits` name the task and set its rates.
  /// Resolves the control against the task catalog (throws std::invalid_argument listing
  /// the valid ones).
  /// Validates the drift target against DriftTargets() only in CheckConfig(), which
  /// subclasses call at the end of their constructor (virtual calls are not available
  /// here).
  Task(MjModelPtr model, TaskConfig config, TaskTraits traits);
  /// Validates the config against this task; throws std::invalid_argument listing the
  /// valid drift targets. Call from the most-derived constructor. (An unknown control is
  /// refused by this constructor, listing the valid ones.)
  void CheckConfig() const;

  /// Default horizon in control steps (may depend on whether drift is active); the
  /// default is TaskTraits::horizon.
  virtual int DefaultHorizon() const { return traits_.horizon; }
  /// Samples the initial state from `rng` into data_ (after mj_resetData).
  virtual void DoReset(std::mt19937_64& rng) = 0;
  /// Runs one control step of physics for an action already clipped to the bounds.
  virtual void DoControlStep(const Eigen::VectorXd& action) = 0;
  /// Moves drift target `target` by (dx, dy). The default, for a task without drift
  /// targets, throws std::invalid_argument naming `target`.
  virtual void ApplyDrift(const std::string& target, double dx, double dy);
  /// Task state outside mjData (e.g. the goal pose), appended to State().
  virtual Eigen::VectorXd ExtraState() const { return Eigen::VectorXd(); }
  /// Restores ExtraState(); `extra` has the size ExtraState() returns.
  virtual void SetExtraState(const Eigen::VectorXd& extra) { (void)extra; }
  /// Adds the task's own constants (units, sizes, success thresholds) to env_kwargs.
  virtual void AddEnvKwargs(Json& kwargs) const { (void)kwargs; }

  /// Id of the model's object `name` of `type`; throws std::logic_error
  /// "<Name()> model: missing <name>" when there is none.
  int ObjectId(mjtObj type, const std::string& name) const {
    return ModelObjectId(*model_, type, name, Name() + " model");
  }
  /// One mj_step; throws SimulationWarning on any MuJoCo warning.
  void PhysicsStep();

  MjModelPtr model_;
  MjDataPtr data_;
  TaskConfig config_;

 private:
  TaskTraits traits_;
  std::string control_;  // Control(), resolved from the catalog
  int step_ = 0;
  bool reset_ = false;
  bool done_ = false;
  double max_reward_ = 0.0;
  std::string divergence_;
};

}  // namespace sgad
