#include "training/dataset.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "model/rng.h"

namespace sgad {

void EpisodeDataset::Validate() const {
  if (episodes.empty()) throw DatasetError("dataset has no episodes");
  const Eigen::Index o = episodes[0].obs.rows(), a = episodes[0].actions.rows();
  if (o == 0) throw DatasetError(fmt::format("episode '{}' has 0 observation dims", episodes[0].name));
  if (a == 0) throw DatasetError(fmt::format("episode '{}' has 0 action dims", episodes[0].name));
  if (!obs_key_dims.empty()) {
    int64_t sum = 0;
    for (int d : obs_key_dims) sum += d;
    if (sum != o) {
      throw DatasetError(fmt::format("obs key widths sum to {}, observations have {} rows", sum, o));
    }
  }
  for (const Episode& e : episodes) {
    if (e.obs.cols() == 0) throw DatasetError(fmt::format("episode '{}' has no steps", e.name));
    if (e.obs.cols() != e.actions.cols()) {
      throw DatasetError(fmt::format("episode '{}' has {} observations but {} actions", e.name,
                                     e.obs.cols(), e.actions.cols()));
    }
    if (e.obs.rows() != o || e.actions.rows() != a) {
      throw DatasetError(fmt::format(
          "episode '{}' has obs dim {} / action dim {}, episode '{}' has {} / {}", e.name,
          e.obs.rows(), e.actions.rows(), episodes[0].name, o, a));
    }
    for (const auto& [m, what] : {std::pair{&e.obs, "observations"}, std::pair{&e.actions, "actions"}}) {
      for (Eigen::Index t = 0; t < m->cols(); ++t) {
        if (!m->col(t).allFinite()) {
          throw DatasetError(fmt::format("episode '{}': {} at step {} hold NaN or Inf", e.name,
                                         what, t));
        }
      }
    }
  }
}

namespace {

Eigen::MatrixXd Stack(const std::vector<Episode>& episodes, const std::vector<int>& ids,
                      Eigen::MatrixXd Episode::*field) {
  Eigen::Index rows = 0, cols = 0;
  for (int i : ids) {
    rows = (episodes.at(static_cast<size_t>(i)).*field).rows();
    cols += (episodes[static_cast<size_t>(i)].*field).cols();
  }
  Eigen::MatrixXd out(rows, cols);
  Eigen::Index c = 0;
  for (int i : ids) {
    const Eigen::MatrixXd& m = episodes[static_cast<size_t>(i)].*field;
    out.middleCols(c, m.cols()) = m;
    c += m.cols();
  }
  return out;
}

}  // namespace

Eigen::MatrixXd EpisodeDataset::StackObs(const std::vector<int>& ids) const {
  return Stack(episodes, ids, &Episode::obs);
}

Eigen::MatrixXd EpisodeDataset::StackActions(const std::vector<int>& ids) const {
  return Stack(episodes, ids, &Episode::actions);
}

std::pair<std::vector<int>, std::vector<int>> SplitEpisodes(int n, double ratio, uint64_t seed) {
  int n_val = static_cast<int>(std::lround(n * ratio));
  if (ratio > 0 && n > 1) n_val = std::max(n_val, 1);
  n_val = std::clamp(n_val, 0, std::max(n - 1, 0));
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  Rng rng(seed, /*stream=*/0x5e11);
  for (int i = n - 1; i > 0; --i) {
    std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(rng.UniformInt(i + 1))]);
  }
  std::vector<int> val(order.begin(), order.begin() + n_val);
  std::vector<int> train(order.begin() + n_val, order.end());
  std::sort(val.begin(), val.end());
  std::sort(train.begin(), train.end());
  return {train, val};
}

namespace {

void CheckReference(const EpisodeDataset& data, const ActionReference& ref) {
  if (ref.dim == 0) return;
  if (ref.dim < 0 || ref.row < 0 || ref.row + ref.dim > data.obs_dim() || ref.dim > data.action_dim()) {
    throw std::invalid_argument(fmt::format(
        "action reference rows {}..{} do not fit observations of {} rows and actions of {}", ref.row,
        ref.row + ref.dim - 1, data.obs_dim(), data.action_dim()));
  }
}

/// Window `start`'s action k relative to its last observed step (clamped like the data);
/// `refs` holds the reference rows alone (ref.dim x T).
Eigen::VectorXd RelativeAction(const Eigen::MatrixXd& actions, const Eigen::MatrixXd& refs,
                               int start, int k, int obs_horizon, const ActionReference& ref) {
  const int last = static_cast<int>(actions.cols()) - 1;
  Eigen::VectorXd a = actions.col(std::clamp(start + k, 0, last));
  a.head(ref.dim) -= refs.col(std::clamp(start + obs_horizon - 1, 0, last));
  return a;
}

}  // namespace

Normalizer FitRelativeActions(const EpisodeDataset& data, const std::vector<int>& ids, int horizon,
                              int obs_horizon, int pad_before, int pad_after,
                              const ActionReference& ref) {
  CheckReference(data, ref);
  const Eigen::Index a = data.action_dim();
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(a, std::numeric_limits<double>::infinity());
  Eigen::VectorXd hi = -lo;
  bool any = false;
  for (int id : ids) {
    const Episode& e = data.episodes.at(static_cast<size_t>(id));
    const Eigen::MatrixXd refs = e.obs.middleRows(ref.row, ref.dim);
    const int length = static_cast<int>(e.obs.cols());
    for (int start = -pad_before; start <= length - horizon + pad_after; ++start) {
      for (int k = 0; k < horizon; ++k) {
        const Eigen::VectorXd r = RelativeAction(e.actions, refs, start, k, obs_horizon, ref);
        lo = lo.cwiseMin(r);
        hi = hi.cwiseMax(r);
        any = true;
      }
    }
  }
  if (!any) throw std::invalid_argument("FitRelativeActions: no windows");
  return Normalizer(lo, hi);
}

SequenceWindows::SequenceWindows(const EpisodeDataset& data, const std::vector<int>& ids,
                                 int horizon, int obs_horizon, int pad_before, int pad_after,
                                 const Normalizer& obs_norm, const Normalizer& action_norm,
                                 const ActionReference& ref)
    : horizon_(horizon), obs_horizon_(obs_horizon), ref_(ref), action_norm_(action_norm) {
  if (horizon < 1 || obs_horizon < 1 || obs_horizon > horizon || pad_before < 0 || pad_after < 0) {
    throw std::invalid_argument("SequenceWindows: bad horizons or padding");
  }
  CheckReference(data, ref);
  for (int id : ids) {
    const Episode& e = data.episodes.at(static_cast<size_t>(id));
    const int episode = static_cast<int>(obs_.size());
    obs_.push_back(obs_norm.Normalize(e.obs).cast<float>());
    if (ref.dim > 0) {
      raw_actions_.push_back(e.actions);
      raw_refs_.push_back(e.obs.middleRows(ref.row, ref.dim));
      actions_.emplace_back(e.actions.rows(), 0);  // only its row count is read
    } else {
      actions_.push_back(action_norm.Normalize(e.actions).cast<float>());
    }
    const int length = static_cast<int>(e.obs.cols());
    for (int start = -pad_before; start <= length - horizon + pad_after; ++start) {
      windows_.push_back(Window{episode, start});
    }
  }
}

void SequenceWindows::Gather(const std::vector<int64_t>& indices, Matrix* obs,
                             Matrix* actions) const {
  const Eigen::Index b = static_cast<Eigen::Index>(indices.size());
  const Eigen::Index o = obs_.empty() ? 0 : obs_[0].rows();
  const Eigen::Index a = actions_.empty() ? 0 : actions_[0].rows();
  obs->resize(o * obs_horizon_, b);
  actions->resize(a * horizon_, b);
  for (Eigen::Index j = 0; j < b; ++j) {
    const Window& w = windows_.at(static_cast<size_t>(indices[static_cast<size_t>(j)]));
    const Matrix& eo = obs_[static_cast<size_t>(w.episode)];
    const Matrix& ea = actions_[static_cast<size_t>(w.episode)];
    const int last = static_cast<int>(eo.cols()) - 1;
    for (int k = 0; k < horizon_; ++k) {
      const int t = std::clamp(w.start + k, 0, last);  // edge padding repeats the end steps
      if (ref_.dim > 0) {
        const size_t e = static_cast<size_t>(w.episode);
        actions->col(j).segment(k * a, a) =
            action_norm_
                .Normalize(RelativeAction(raw_actions_[e], raw_refs_[e], w.start, k, obs_horizon_, ref_))
                .cast<float>();
      } else {
        actions->col(j).segment(k * a, a) = ea.col(t);
      }
      if (k < obs_horizon_) obs->col(j).segment(k * o, o) = eo.col(t);
    }
  }
}

void SequenceWindows::GatherTrajectories(const std::vector<int64_t>& indices, Matrix* obs,
                                         Matrix* traj) const {
  Matrix actions;
  Gather(indices, obs, &actions);
  const Eigen::Index o = obs_.empty() ? 0 : obs_[0].rows();
  const Eigen::Index a = actions_.empty() ? 0 : actions_[0].rows();
  const Eigen::Index d = a + o;
  traj->resize(d * horizon_, actions.cols());
  for (Eigen::Index j = 0; j < actions.cols(); ++j) {
    const Window& w = windows_.at(static_cast<size_t>(indices[static_cast<size_t>(j)]));
    const Matrix& eo = obs_[static_cast<size_t>(w.episode)];
    const int last = static_cast<int>(eo.cols()) - 1;
    for (int k = 0; k < horizon_; ++k) {
      const int t = std::clamp(w.start + k, 0, last);
      traj->col(j).segment(k * d, a) = actions.col(j).segment(k * a, a);
      traj->col(j).segment(k * d + a, o) = eo.col(t);
    }
  }
}

}  // namespace sgad
