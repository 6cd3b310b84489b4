#include "model/scheduler.h"

#include <stdexcept>

#include "model/ddpm.h"
#include "model/edm.h"
#include "model/flow_matching.h"

namespace sgad {

Matrix NormalDraws(int rows, std::vector<Rng>* rngs) {
  Matrix out(rows, static_cast<Eigen::Index>(rngs->size()));
  for (Eigen::Index b = 0; b < out.cols(); ++b) {
    Rng& rng = (*rngs)[static_cast<size_t>(b)];
    for (int r = 0; r < rows; ++r) out(r, b) = static_cast<float>(rng.Normal());
  }
  return out;
}

Matrix Scheduler::InitialSample(int dim, std::vector<Rng>* rngs, const SampleOptions& options,
                                double signal_scale, double noise_scale) const {
  const Eigen::Index batch = static_cast<Eigen::Index>(rngs->size());
  if (options.first_step < 0 || options.first_step >= num_steps()) {
    throw std::invalid_argument(name() + ": first_step " + std::to_string(options.first_step) +
                                " outside [0, " + std::to_string(num_steps()) + ")");
  }
  if (!options.initial) {
    if (options.first_step != 0) {
      throw std::invalid_argument(name() + ": first_step > 0 needs an initial sample");
    }
    return static_cast<float>(noise_scale) * NormalDraws(dim, rngs);
  }
  const Matrix& init = *options.initial;
  if (init.rows() != dim || init.cols() != batch) {
    throw std::invalid_argument(name() + ": initial sample is " + std::to_string(init.rows()) +
                                " x " + std::to_string(init.cols()) + ", expected " +
                                std::to_string(dim) + " x " + std::to_string(batch));
  }
  if (!options.noise_initial) return init;
  return static_cast<float>(signal_scale) * init +
         static_cast<float>(noise_scale) * NormalDraws(dim, rngs);
}

void Scheduler::PrepareBatch(const Matrix& x0, TrainingBatch* out) {
  out->input.resize(x0.rows(), x0.cols());
  out->target.resize(x0.rows(), x0.cols());
  out->level.resize(x0.cols());
  out->weight = Vector::Ones(x0.cols());
}

void Scheduler::NotifyPrediction(StepHook* hook, StepContext ctx, Matrix* sample,
                                 Matrix* prediction) {
  if (!hook) return;
  ctx.sample = sample;
  ctx.prediction = prediction;
  hook->OnPrediction(ctx);
}

void Scheduler::NotifyStepEnd(StepHook* hook, StepContext ctx, Matrix* sample, Matrix* prediction) {
  if (!hook) return;
  ctx.sample = sample;
  ctx.prediction = prediction;
  hook->OnStepEnd(ctx);
}

std::unique_ptr<Scheduler> MakeScheduler(const SchedulerConfig& config) {
  if (config.type == "ddpm") return std::make_unique<DdpmScheduler>(config.diffusion);
  if (config.type == "ddim") return std::make_unique<DdimScheduler>(config.diffusion);
  if (config.type == "edm") return std::make_unique<EdmScheduler>(config.edm);
  if (config.type == "flow") return std::make_unique<FlowMatchingScheduler>(config.flow);
  throw std::invalid_argument("MakeScheduler: unknown scheduler '" + config.type + "'");
}

}  // namespace sgad
