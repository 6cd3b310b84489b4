#pragma once

// In-memory demonstration data and Diffusion Policy's windowing of it: windows of H
// steps whose first To observations condition the H actions, padded at episode edges by
// repeating the first / last step (SequenceSampler with pad_before = To - 1 and
// pad_after = h - 1).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/normalizer.h"
#include "model/parameters.h"

namespace sgad {

/// Bad training data: empty, inconsistent shapes, or non-finite values. The message
/// names the episode and what is wrong.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One demonstration: T steps of observations and actions, one column per step.
struct Episode {
  std::string name;         ///< e.g. "demo_0", used in messages
  Eigen::MatrixXd obs;      ///< (O x T), environment units
  Eigen::MatrixXd actions;  ///< (A x T), environment units
};

/// A set of demonstrations with equal O and A.
struct EpisodeDataset {
  std::vector<Episode> episodes;  ///< in file order
  /// Width of each observation key, in the order the keys were concatenated (empty when
  /// the data did not come from named keys).
  std::vector<int> obs_key_dims;

  /// Checks the dataset is non-empty, every episode has >= 1 step, equal lengths of
  /// obs and actions, one O and one A, and finite values. Throws DatasetError.
  void Validate() const;
  /// O (0 when empty).
  int obs_dim() const { return episodes.empty() ? 0 : static_cast<int>(episodes[0].obs.rows()); }
  /// A (0 when empty).
  int action_dim() const {
    return episodes.empty() ? 0 : static_cast<int>(episodes[0].actions.rows());
  }
  /// All observations of the given episodes side by side (O x sum T).
  Eigen::MatrixXd StackObs(const std::vector<int>& ids) const;
  /// All actions of the given episodes side by side (A x sum T).
  Eigen::MatrixXd StackActions(const std::vector<int>& ids) const;
};

/// Splits episode indices 0..n-1 into (train, validation): round(n * ratio) validation
/// episodes (at least 1 if ratio > 0 and n > 1, never all), chosen with `seed`.
/// Both lists ascending. Thread-safe.
std::pair<std::vector<int>, std::vector<int>> SplitEpisodes(int n, double ratio, uint64_t seed);

/// Rows of an observation step that actions are relative to (PolicyConfig's
/// action_reference): every action's first `dim` entries minus rows row..row+dim-1 of the
/// window's last observed step. dim 0: absolute actions.
struct ActionReference {
  int row = 0;  ///< first observation row
  int dim = 0;  ///< width; 0 = none
};

/// The action normalizer of relative actions: fitted (as Normalizer::Fit fits) to the
/// actions of every window of episodes `ids` (windows as SequenceWindows makes them) made
/// relative to `ref`, in one pass without storing them. Throws std::invalid_argument on a
/// reference outside the data's rows or on no windows.
Normalizer FitRelativeActions(const EpisodeDataset& data, const std::vector<int>& ids, int horizon,
                              int obs_horizon, int pad_before, int pad_after,
                              const ActionReference& ref);

/// Windows of a set of episodes, normalized once at construction. Immutable; thread-safe.
class SequenceWindows {
 public:
  /// Windows of `horizon` steps over episodes `ids` of `data`, starting at
  /// -pad_before .. T - horizon + pad_after. Data are normalized with the normalizers;
  /// with a reference (ref.dim > 0) each window's actions are made relative to it before
  /// `action_norm` (fitted to RelativeWindowActions) normalizes them.
  SequenceWindows(const EpisodeDataset& data, const std::vector<int>& ids, int horizon,
                  int obs_horizon, int pad_before, int pad_after, const Normalizer& obs_norm,
                  const Normalizer& action_norm, const ActionReference& ref = {});

  /// Number of windows.
  int64_t size() const { return static_cast<int64_t>(windows_.size()); }
  /// Writes windows `indices` as columns: obs (O*To x B), the first To observations of
  /// each window flattened step-major; actions (A*H x B) likewise.
  void Gather(const std::vector<int64_t>& indices, Matrix* obs, Matrix* actions) const;
  /// Gather for policies that predict observations: `traj` ((A+O)*H x B) holds each
  /// step's [action; observation] (padded like the actions); obs as in Gather.
  void GatherTrajectories(const std::vector<int64_t>& indices, Matrix* obs, Matrix* traj) const;

 private:
  struct Window {
    int episode;  // index into obs_/actions_
    int start;    // first step, may be negative (padding)
  };
  int horizon_, obs_horizon_;
  std::vector<Matrix> obs_, actions_;  // normalized, per episode (actions: absolute only)
  // Relative actions: per episode the raw actions and the reference rows alone
  // (environment units), made relative and normalized per window in Gather.
  ActionReference ref_;
  Normalizer action_norm_;
  std::vector<Eigen::MatrixXd> raw_actions_, raw_refs_;
  std::vector<Window> windows_;
};

}  // namespace sgad
