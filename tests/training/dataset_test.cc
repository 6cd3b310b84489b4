// Dataset validation, the episode split and Diffusion Policy's window padding.

#include "training/dataset.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

/// Episode whose obs at step t is (t + offset) and action is (10 t + offset).
Episode Ramp(const std::string& name, int length, double offset) {
  Episode e;
  e.name = name;
  e.obs.resize(1, length);
  e.actions.resize(1, length);
  for (int t = 0; t < length; ++t) {
    e.obs(0, t) = t + offset;
    e.actions(0, t) = 10 * t + offset;
  }
  return e;
}

TEST_CASE("Windows are padded at episode edges like Diffusion Policy's SequenceSampler") {
  EpisodeDataset data;
  data.episodes.push_back(Ramp("demo_0", 5, 0));
  // Identity-like normalizers so the window values are readable: obs [-1,1] <- [-1,1].
  const Normalizer id(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  const Normalizer act(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  // H = 4, To = 2, h = 2: pad_before 1, pad_after 1 -> starts -1 .. 5 - 4 + 1 = 2.
  SequenceWindows w(data, {0}, 4, 2, 1, 1, id, act);
  REQUIRE(w.size() == 4);
  Matrix obs, actions;
  w.Gather({0, 1, 3}, &obs, &actions);
  // Start -1: obs (0, 0); actions (0, 0, 10, 20).
  CHECK(obs.col(0) == Vector((Vector(2) << 0, 0).finished()));
  CHECK(actions.col(0) == Vector((Vector(4) << 0, 0, 10, 20).finished()));
  // Start 0: obs (0, 1); actions (0, 10, 20, 30).
  CHECK(obs.col(1) == Vector((Vector(2) << 0, 1).finished()));
  CHECK(actions.col(1) == Vector((Vector(4) << 0, 10, 20, 30).finished()));
  // Start 2: obs (2, 3); actions (20, 30, 40, 40) - the last step repeated.
  CHECK(obs.col(2) == Vector((Vector(2) << 2, 3).finished()));
  CHECK(actions.col(2) == Vector((Vector(4) << 20, 30, 40, 40).finished()));
}

TEST_CASE("Trajectories interleave each step's action and observation, padded alike") {
  EpisodeDataset data;
  data.episodes.push_back(Ramp("demo_0", 5, 0));
  const Normalizer id(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  SequenceWindows w(data, {0}, 4, 2, 1, 1, id, id);
  Matrix obs, traj, obs_only, actions;
  w.GatherTrajectories({0, 3}, &obs, &traj);
  w.Gather({0, 3}, &obs_only, &actions);
  CHECK(obs == obs_only);
  REQUIRE(traj.rows() == 8);
  // Start -1: steps (a, o) = (0, 0), (0, 0), (10, 1), (20, 2).
  CHECK(traj.col(0) == Vector((Vector(8) << 0, 0, 0, 0, 10, 1, 20, 2).finished()));
  // Start 2: (20, 2), (30, 3), (40, 4), (40, 4): the last step repeated in both.
  CHECK(traj.col(1) == Vector((Vector(8) << 20, 2, 30, 3, 40, 4, 40, 4).finished()));
}

TEST_CASE("Windows of multi-dimensional data are flattened step-major") {
  EpisodeDataset data;
  Episode e;
  e.name = "demo_0";
  e.obs = Eigen::MatrixXd(2, 3);
  e.obs << 1, 2, 3, -1, -2, -3;
  e.actions = e.obs * 10;
  data.episodes.push_back(e);
  const Normalizer n = Normalizer::Fit(e.obs), na = Normalizer::Fit(e.actions);
  SequenceWindows w(data, {0}, 2, 2, 0, 0, n, na);
  Matrix obs, actions;
  w.Gather({0}, &obs, &actions);
  // obs column: (step 0: dim0, dim1, step 1: dim0, dim1) normalized: 1 -> -1, -1 -> 1, 2 -> 0, -2 -> 0.
  CHECK(obs(0, 0) == Approx(-1));
  CHECK(obs(1, 0) == Approx(1));
  CHECK(obs(2, 0) == Approx(0));
  CHECK(obs(3, 0) == Approx(0));
}

TEST_CASE("The episode split is seeded, disjoint and never empties the training set") {
  auto [train, val] = SplitEpisodes(50, 0.1, 3);
  CHECK(val.size() == 5);
  CHECK(train.size() == 45);
  auto [train2, val2] = SplitEpisodes(50, 0.1, 3);
  CHECK(val == val2);
  CHECK(SplitEpisodes(50, 0.1, 4).second != val);
  for (int v : val) CHECK(std::find(train.begin(), train.end(), v) == train.end());
  CHECK(SplitEpisodes(3, 0.01, 0).second.size() == 1);  // at least one
  CHECK(SplitEpisodes(1, 0.5, 0).second.empty());       // never all
  CHECK(SplitEpisodes(10, 0.0, 0).second.empty());
}

TEST_CASE("Bad datasets fail with a message naming the problem") {
  EpisodeDataset empty;
  CHECK_THROWS_WITH(empty.Validate(), Catch::Contains("no episodes"));
  EpisodeDataset nan;
  nan.episodes.push_back(Ramp("demo_0", 4, 0));
  nan.episodes[0].actions(0, 2) = std::nan("");
  CHECK_THROWS_WITH(nan.Validate(), Catch::Contains("demo_0") && Catch::Contains("step 2"));
  EpisodeDataset mismatch;
  mismatch.episodes.push_back(Ramp("demo_0", 4, 0));
  mismatch.episodes.push_back(Ramp("demo_1", 4, 0));
  mismatch.episodes[1].obs = Eigen::MatrixXd::Zero(2, 4);
  CHECK_THROWS_WITH(mismatch.Validate(), Catch::Contains("demo_1"));
  EpisodeDataset lengths;
  lengths.episodes.push_back(Ramp("demo_0", 4, 0));
  lengths.episodes[0].actions = Eigen::MatrixXd::Zero(1, 3);
  CHECK_THROWS_WITH(lengths.Validate(), Catch::Contains("4 observations but 3 actions"));
  EpisodeDataset widths;
  widths.episodes.push_back(Ramp("demo_0", 4, 0));
  widths.obs_key_dims = {1, 2};
  CHECK_THROWS_WITH(widths.Validate(), Catch::Contains("widths sum to 3, observations have 1 rows"));
}

TEST_CASE("Relative actions are each window's actions minus its last observed reference") {
  EpisodeDataset data;
  data.episodes.push_back(Ramp("demo_0", 5, 0));  // obs t, action 10 t
  const Normalizer id(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  const ActionReference ref{0, 1};
  // H = 4, To = 2, pad 1 / 1: starts -1 .. 2; the reference is obs(clamp(start + 1)).
  // Offsets: start -1 (reference obs 0) 0, 0, 10, 20; start 0 (obs 1) -1, 9, 19, 29;
  // start 1 (obs 2) 8, 18, 28, 38; start 2 (obs 3, the last action repeated) 17, 27, 37, 37.
  const Normalizer fitted = FitRelativeActions(data, {0}, 4, 2, 1, 1, ref);
  CHECK(fitted.min()(0) == -1);
  CHECK(fitted.max()(0) == 38);
  SequenceWindows w(data, {0}, 4, 2, 1, 1, id, id, ref);
  Matrix obs, actions;
  w.Gather({1, 3}, &obs, &actions);
  CHECK(actions.col(0) == Vector((Vector(4) << -1, 9, 19, 29).finished()));
  CHECK(actions.col(1) == Vector((Vector(4) << 17, 27, 37, 37).finished()));
  CHECK(obs.col(1) == Vector((Vector(2) << 2, 3).finished()));  // observations stay absolute
  // The normalizer applies after the reference: [-1, 1] <- [-10, 30] halves and shifts.
  const Normalizer wide(Eigen::VectorXd::Constant(1, -10), Eigen::VectorXd::Constant(1, 30));
  SequenceWindows scaled(data, {0}, 4, 2, 1, 1, id, wide, ref);
  scaled.Gather({1}, &obs, &actions);
  CHECK(actions(0, 0) == Approx((-1.0 + 10) / 20 - 1));
  CHECK_THROWS_WITH(SequenceWindows(data, {0}, 4, 2, 1, 1, id, id, ActionReference{1, 1}),
                    Catch::Contains("do not fit observations of 1 rows"));
  CHECK_THROWS_AS(FitRelativeActions(data, {0}, 4, 2, 1, 1, ActionReference{0, 2}),
                  std::invalid_argument);
  CHECK_THROWS_WITH(FitRelativeActions(data, {0}, 8, 2, 0, 0, ref), Catch::Contains("no windows"));
}

}  // namespace
}  // namespace sgad
