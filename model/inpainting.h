#pragma once

// Observation inpainting for policies that predict observations with actions and take
// no observation conditioning (PolicyConfig::obs_as_global_cond false): the To observed
// steps of a trajectory are set to the observations before every network evaluation and
// on the result, so the network fills in only what is not observed.
//
// Trajectories are (D*H x B), D = A + O, step k holding [action (A); observation (O)];
// the observations of step k < To are the observed ones.

#include <memory>

#include "model/parameters.h"
#include "model/scheduler.h"

namespace sgad {

/// Writes the observed steps into trajectories. Immutable after construction; Apply is
/// thread-safe on distinct matrices.
class ObservationInpainting {
 public:
  /// `obs` (O*To x B): normalized observation histories, oldest first, one column per
  /// trajectory. Throws std::invalid_argument on inconsistent sizes.
  ObservationInpainting(int action_dim, int obs_dim, int obs_horizon, Matrix obs);

  /// Sets the observation rows of steps 0..To-1 of every column of `traj` (D*H' x B for
  /// any H' >= To) to the observations. Throws std::invalid_argument on a shape mismatch.
  void Apply(Matrix* traj) const;
  /// Apply on a block of columns [begin, begin + traj->cols()) of the observations.
  void Apply(Eigen::Ref<Matrix> traj, Eigen::Index begin) const;

  /// 1 for every row of a (D*H) trajectory the network must predict, 0 for the observed
  /// rows (a loss mask).
  Vector PredictedRows(int horizon) const;

 private:
  int action_dim_, obs_dim_, obs_horizon_;
  Matrix obs_;
};

/// A StepHook that inpaints the sample before forwarding each call to an inner hook
/// (may be null), so guidance sees the trajectory the network was evaluated at. Not
/// thread-safe; one per sampling run.
class InpaintingHook final : public StepHook {
 public:
  /// `inpainting` and `inner` are not owned and must outlive the hook.
  InpaintingHook(const ObservationInpainting* inpainting, StepHook* inner);
  void OnPrediction(StepContext& ctx) override;
  void OnStepEnd(StepContext& ctx) override;

 private:
  const ObservationInpainting* inpainting_;
  StepHook* inner_;
};

}  // namespace sgad
