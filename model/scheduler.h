#pragma once

// The scheduler interface: each scheduler defines what the network is trained to predict
// (MakeTrainingBatch) and how samples are drawn (Sample). Sampling exposes a per-step
// hook so guidance (Self-GAD) can act at every denoising step, and can start
// from a given sample (warm start).
//
// Conventions. Samples are (dim x B) matrices in the policy's normalized space. At every
// step the current sample is x = signal_scale * x0 + noise_scale * eps for some clean x0
// and unit Gaussian eps: DDPM/DDIM signal sqrt(alpha_bar_t), noise sqrt(1-alpha_bar_t);
// EDM signal 1, noise sigma; flow matching signal t, noise 1-t (t = 0 noise, 1 data).
// Randomness while sampling comes from one Rng per sample (column), so a column's result
// depends only on its own seed and conditioning.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/policy_config.h"
#include "model/rng.h"

namespace sgad {

/// What the network predicts.
enum class Prediction {
  kEpsilon,   ///< the noise (DDPM, DDIM)
  kSample,    ///< the clean sample x0; for EDM, the preconditioned denoiser D(x; sigma)
  kVelocity,  ///< dx/dt of the flow (flow matching)
};

/// Network inputs and regression targets for one training batch. The loss is
/// mean_b weight[b] * mean_d (net(input, level)[d,b] - target[d,b])^2.
struct TrainingBatch {
  Matrix input;   ///< network input (dim x B): the noisy sample, preconditioned if needed
  Vector level;   ///< per-sample noise level in embedding units
  Matrix target;  ///< what the network should output (dim x B)
  Vector weight;  ///< per-sample loss weight
};

/// The network as the scheduler sees it: out = net(input, level) with the conditioning
/// already bound. input (dim x B), level (B), out (dim x B).
using ModelFn = std::function<void(const Matrix& input, const Vector& level, Matrix* out)>;

/// What a StepHook sees and may change at one denoising step.
struct StepContext {
  int step = 0;        ///< index in the schedule, 0-based
  int num_steps = 0;   ///< steps in the schedule
  int stage = 0;       ///< model evaluation within the step (Heun's corrector is 1)
  double signal_scale = 1.0;  ///< of `sample` (see file comment)
  double noise_scale = 1.0;   ///< of `sample`
  Prediction kind = Prediction::kEpsilon;  ///< what `prediction` holds
  Matrix* sample = nullptr;      ///< the sample the prediction was made at (mutable)
  Matrix* prediction = nullptr;  ///< the model's prediction for `sample` (mutable)
};

/// Per-step callbacks of a sampling loop. Default: no-ops. Called on the sampling
/// thread; implementations need no locking unless they share state across calls.
class StepHook {
 public:
  virtual ~StepHook() = default;
  /// After each model evaluation and before the update uses it: may modify
  /// *ctx.prediction (e.g. eps <- eps + beta * dL/dx_t) or *ctx.sample.
  virtual void OnPrediction(StepContext& ctx) { (void)ctx; }
  /// After each update: *ctx.sample is the new sample and the scales are its own; may
  /// modify it (e.g. flow matching guidance a <- a - beta * dL/da).
  virtual void OnStepEnd(StepContext& ctx) { (void)ctx; }
};

/// How a sampling run starts.
struct SampleOptions {
  /// Start from this sample (dim x B) instead of pure noise; not owned, may be null.
  const Matrix* initial = nullptr;
  /// With `initial`, the first schedule step to run (skips earlier, noisier steps).
  int first_step = 0;
  /// With `initial`: treat it as clean and noise it to the level of `first_step`
  /// (x = signal*initial + noise*eps, one draw per sample); otherwise use it as is.
  bool noise_initial = false;
};

/// A training target and sampling loop. Implementations are immutable after
/// construction; Sample and MakeTrainingBatch are thread-safe for distinct RNGs.
class Scheduler {
 public:
  virtual ~Scheduler() = default;

  /// "ddpm", "ddim", "edm" or "flow".
  virtual std::string name() const = 0;
  /// What the network is trained to output (for EDM, the raw network learns the
  /// preconditioned target, but hooks see D(x; sigma) as kSample).
  virtual Prediction prediction() const = 0;
  /// Steps of the sampling schedule.
  virtual int num_steps() const = 0;
  /// Network evaluations per sample in a full sampling run.
  virtual int evaluations() const { return num_steps(); }

  /// Noises clean samples x0 (dim x B) with draws from `rng` and fills the batch.
  virtual void MakeTrainingBatch(const Matrix& x0, Rng& rng, TrainingBatch* out) const = 0;

  /// Draws B = rngs->size() samples of size dim. `hook` may be null.
  virtual Matrix Sample(const ModelFn& model, int dim, std::vector<Rng>* rngs,
                        const SampleOptions& options = {}, StepHook* hook = nullptr) const = 0;

 protected:
  /// The starting sample for `options` at a step whose sample has the given scales;
  /// checks the options (throws std::invalid_argument).
  Matrix InitialSample(int dim, std::vector<Rng>* rngs, const SampleOptions& options,
                       double signal_scale, double noise_scale) const;
  /// Sizes `out` for clean samples x0 (dim x B) and sets every weight to 1.
  static void PrepareBatch(const Matrix& x0, TrainingBatch* out);
  /// Calls hook->OnPrediction (if any) with a context for this evaluation.
  static void NotifyPrediction(StepHook* hook, StepContext ctx, Matrix* sample, Matrix* prediction);
  /// Calls hook->OnStepEnd (if any) for the new sample with its scales.
  static void NotifyStepEnd(StepHook* hook, StepContext ctx, Matrix* sample, Matrix* prediction);
};

/// Standard normal draws (rows x rngs.size()): column b from rngs[b], in row order.
Matrix NormalDraws(int rows, std::vector<Rng>* rngs);

/// The scheduler named by config.type.
std::unique_ptr<Scheduler> MakeScheduler(const SchedulerConfig& config);

}  // namespace sgad
