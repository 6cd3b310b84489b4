#include "model/inpainting.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace sgad {

ObservationInpainting::ObservationInpainting(int action_dim, int obs_dim, int obs_horizon,
                                             Matrix obs)
    : action_dim_(action_dim), obs_dim_(obs_dim), obs_horizon_(obs_horizon), obs_(std::move(obs)) {
  if (action_dim_ < 1 || obs_dim_ < 1 || obs_horizon_ < 1 ||
      obs_.rows() != static_cast<Eigen::Index>(obs_dim_) * obs_horizon_) {
    throw std::invalid_argument("ObservationInpainting: observation histories have " +
                                std::to_string(obs_.rows()) + " rows, expected O*To = " +
                                std::to_string(obs_dim_ * obs_horizon_));
  }
}

void ObservationInpainting::Apply(Matrix* traj) const { Apply(Eigen::Ref<Matrix>(*traj), 0); }

void ObservationInpainting::Apply(Eigen::Ref<Matrix> traj, Eigen::Index begin) const {
  const Eigen::Index d = action_dim_ + obs_dim_;
  if (traj.rows() % d != 0 || traj.rows() / d < obs_horizon_ || begin < 0 ||
      begin + traj.cols() > obs_.cols()) {
    throw std::invalid_argument("ObservationInpainting: trajectories of " +
                                std::to_string(traj.rows()) + " x " + std::to_string(traj.cols()) +
                                " do not match D = " + std::to_string(d) + ", To = " +
                                std::to_string(obs_horizon_) + " and " +
                                std::to_string(obs_.cols()) + " observations");
  }
  for (int k = 0; k < obs_horizon_; ++k) {
    traj.middleRows(k * d + action_dim_, obs_dim_) =
        obs_.block(static_cast<Eigen::Index>(k) * obs_dim_, begin, obs_dim_, traj.cols());
  }
}

Vector ObservationInpainting::PredictedRows(int horizon) const {
  const int d = action_dim_ + obs_dim_;
  Vector mask = Vector::Ones(static_cast<Eigen::Index>(d) * horizon);
  for (int k = 0; k < obs_horizon_ && k < horizon; ++k) {
    mask.segment(static_cast<Eigen::Index>(k) * d + action_dim_, obs_dim_).setZero();
  }
  return mask;
}

InpaintingHook::InpaintingHook(const ObservationInpainting* inpainting, StepHook* inner)
    : inpainting_(inpainting), inner_(inner) {}

void InpaintingHook::OnPrediction(StepContext& ctx) {
  inpainting_->Apply(ctx.sample);
  if (inner_) inner_->OnPrediction(ctx);
}

void InpaintingHook::OnStepEnd(StepContext& ctx) {
  if (inner_) inner_->OnStepEnd(ctx);
}

}  // namespace sgad
