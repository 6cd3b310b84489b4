#include "training/learner.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "model/inpainting.h"
#include "training/loss.h"

namespace sgad {

struct Learner::Shard {
  std::unique_ptr<Denoiser::Tape> tape;
  Matrix out, dout;
  Vector grad;
  double loss = 0;
};

Learner::Learner(const PolicyConfig& policy, const TrainConfig& train)
    : network_(MakeDenoiser<float>(policy.network, ShapeOf(policy),
                                   static_cast<uint64_t>(train.seed))),
      scheduler_(MakeScheduler(policy.scheduler)),
      optimizer_(train.optimizer, network_->layout().size()),
      ema_(train.ema, network_->params()),
      policy_(policy) {
  for (int s = 0; s < train.num_shards; ++s) {
    auto shard = std::make_unique<Shard>();
    shard->tape = network_->NewTape();
    shards_.push_back(std::move(shard));
  }
}

Learner::~Learner() = default;

double Learner::LossAndGradient(const Matrix& x0, const Matrix& obs, Rng& rng, Vector* grad) {
  if (x0.cols() != obs.cols() || x0.cols() == 0) {
    throw std::invalid_argument("Learner: x0 and obs need the same, non-zero number of columns");
  }
  const DenoiserShape& shape = network_->shape();
  const Eigen::Index history_rows = static_cast<Eigen::Index>(policy_.obs_dim) * policy_.obs_horizon;
  if (x0.rows() != shape.sample_dim() || obs.rows() != history_rows) {
    throw std::invalid_argument("Learner: expected x0 with " + std::to_string(shape.sample_dim()) +
                                " rows and obs with " + std::to_string(history_rows) +
                                ", got " + std::to_string(x0.rows()) + " and " +
                                std::to_string(obs.rows()));
  }
  scheduler_->MakeTrainingBatch(x0, rng, &batch_);
  const bool inpaint = policy_.inpaints_obs();
  const Matrix no_cond(0, inpaint ? x0.cols() : 0);
  const Matrix& cond = inpaint ? no_cond : obs;
  if (inpaint) {
    // The network sees the observed steps clean and is not asked to predict them.
    const ObservationInpainting inpainting(policy_.action_dim, policy_.obs_dim,
                                           policy_.obs_horizon, obs);
    inpainting.Apply(&batch_.input);
    if (predicted_rows_.size() != x0.rows()) predicted_rows_ = inpainting.PredictedRows(policy_.horizon);
  }
  const Eigen::Index batch = x0.cols();
  const int num_shards = static_cast<int>(std::min<Eigen::Index>(
      static_cast<Eigen::Index>(shards_.size()), batch));
  const Denoiser& net = *network_;
  const Eigen::Index size = net.layout().size();

#pragma omp parallel for num_threads(num_shards) schedule(static, 1)
  for (int s = 0; s < num_shards; ++s) {
    Shard& sh = *shards_[static_cast<size_t>(s)];
    const Eigen::Index begin = batch * s / num_shards, end = batch * (s + 1) / num_shards;
    const Eigen::Index n = end - begin;
    net.Forward(batch_.input.middleCols(begin, n), cond.middleCols(begin, n),
                batch_.level.segment(begin, n), &sh.out, grad ? sh.tape.get() : nullptr);
    sh.loss = WeightedMseLoss<float>(sh.out, batch_.target.middleCols(begin, n),
                                     batch_.weight.segment(begin, n), batch, &sh.dout,
                                     inpaint ? &predicted_rows_ : nullptr);
    if (grad) {
      sh.grad.setZero(size);
      net.Backward(sh.tape.get(), sh.dout, &sh.grad, nullptr);
    }
  }
  double loss = 0;
  if (grad) grad->setZero(size);
  for (int s = 0; s < num_shards; ++s) {
    loss += shards_[static_cast<size_t>(s)]->loss;
    if (grad) *grad += shards_[static_cast<size_t>(s)]->grad;
  }
  return loss;
}

double Learner::Loss(const Matrix& x0, const Matrix& obs, Rng& rng) {
  return LossAndGradient(x0, obs, rng, nullptr);
}

double Learner::Step(const Matrix& x0, const Matrix& obs, double lr, Rng& rng) {
  const double loss = LossAndGradient(x0, obs, rng, &grad_);
  const int64_t updates_done = optimizer_.step();
  optimizer_.Step(&network_->mutable_params(), grad_, lr);
  ema_.Update(network_->params(), updates_done);
  return loss;
}

}  // namespace sgad
