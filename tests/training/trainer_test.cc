// Training end to end on a small robomimic file the test writes: the loss decreases,
// checkpoints are written and load, and resuming continues the run exactly.

#include "training/trainer.h"

#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>

#include "training/demo_loader.h"
#include "model/policy.h"
#include "model/rng.h"
#include "tests/support/toy_demos.h"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;

fs::path TempPath(const std::string& name) {
  return testing::TestTempPath("sgad_trainer_test", name);
}

/// Each test case uses its own file name: ctest runs test cases in parallel.
fs::path WriteDemos(const std::string& name, int n, int length) {
  return testing::WriteCircleDemos(TempPath(name).string(), n, length);
}

TrainingRunConfig SmallRun() {
  TrainingRunConfig c;
  c.policy.horizon = 8;
  c.policy.obs_horizon = 2;
  c.policy.action_horizon = 4;
  c.policy.obs_keys = {"pos", "phase"};
  c.policy.network.hidden_dim = 64;
  c.policy.network.num_blocks = 2;
  c.policy.network.time_embed_dim = 16;
  c.policy.scheduler.type = "ddpm";
  c.train.batch_size = 64;
  c.train.num_steps = 300;
  c.train.warmup_steps = 20;
  c.train.optimizer.lr = 1e-3;
  c.train.val_ratio = 0.2;
  c.train.val_every = 100;
  c.train.val_batches = 2;
  c.train.checkpoint_every = 100;
  c.train.seed = 5;
  return c;
}

/// An observation history (pos, phase) like the circle demonstrations' (O = 3, To = 2).
Eigen::MatrixXd DemoHistory() {
  Eigen::MatrixXd hist(3, 2);
  hist << 356, 356 - 1.1, 256, 256 + 15, 1, 1;
  return hist;
}

/// Samples one chunk of a SmallRun() model for `hist` and checks it is (2 x 8), finite
/// and near the demonstrated positions.
std::vector<Eigen::MatrixXd> CheckSamplesNearDemos(const Policy& policy, const Eigen::MatrixXd& hist) {
  const auto chunks = policy.Sample({hist}, {1});
  REQUIRE(chunks[0].rows() == 2);
  REQUIRE(chunks[0].cols() == 8);
  CHECK(chunks[0].allFinite());
  CHECK(chunks[0].minCoeff() > 100);
  CHECK(chunks[0].maxCoeff() < 412);
  return chunks;
}

TEST_CASE("Training on a small robomimic dataset decreases the loss and the model samples") {
  const EpisodeDataset data = LoadRobomimicEpisodes(WriteDemos("decrease.hdf5", 10, 40).string(), {"pos", "phase"});
  REQUIRE(data.obs_dim() == 3);
  REQUIRE(data.action_dim() == 2);
  Trainer trainer(SmallRun(), data);
  CHECK(trainer.config().policy.obs_dim == 3);
  CHECK(trainer.num_val_windows() > 0);
  const double before = trainer.ValidationLoss();
  std::vector<double> val_losses;
  int calls = 0, checkpoints = 0;
  double first_loss = 0, last_loss = 0;
  const fs::path out = TempPath("decrease_model.h5");
  trainer.Run(out.string(), [&](const TrainProgress& p) {
    ++calls;
    if (p.step == 1) first_loss = p.loss;
    last_loss = p.loss;
    if (p.val_loss) val_losses.push_back(*p.val_loss);
    checkpoints += p.checkpointed ? 1 : 0;
    CHECK(p.lr <= 1e-3 + 1e-12);
  });
  CHECK(calls == 300);
  CHECK(checkpoints == 3);
  REQUIRE(val_losses.size() == 3);
  INFO("val before " << before << ", after " << val_losses.back() << "; train " << first_loss << " -> " << last_loss);
  CHECK(val_losses.back() < 0.5 * before);
  CHECK(last_loss < 0.5 * first_loss);

  // The written model loads back and samples chunks near the demonstrated positions.
  const Policy policy = Policy::Load(out.string());
  CheckSamplesNearDemos(policy, DemoHistory());
}

TEST_CASE("A policy with actions relative to an observation key trains and serves absolute chunks") {
  const EpisodeDataset data = LoadRobomimicEpisodes(WriteDemos("relative.hdf5", 10, 40).string(), {"pos", "phase"});
  TrainingRunConfig c = SmallRun();
  c.policy.action_reference = "pos";
  Trainer trainer(c, data);
  CHECK(trainer.config().policy.action_reference_row == 0);
  CHECK(trainer.config().policy.action_reference_dim == 2);
  const double before = trainer.ValidationLoss();
  const fs::path out = TempPath("relative_model.h5");
  trainer.Run(out.string());
  const double after = trainer.ValidationLoss();
  INFO("val before " << before << ", after " << after);
  CHECK(after < 0.5 * before);
  const Policy policy = Policy::Load(out.string());
  CHECK(policy.config().action_reference == "pos");
  const Eigen::MatrixXd hist = DemoHistory();
  const auto chunks = CheckSamplesNearDemos(policy, hist);
  // The demonstrations move a few units a step: the first actions start near the position.
  CHECK((chunks[0].col(1) - hist.col(1).head<2>()).norm() < 40);

  // The reference must be a key of the dataset, at the rows a set value names.
  c.policy.action_reference = "phase";  // 1 wide: the first action dim only
  CHECK(Trainer(c, data).config().policy.action_reference_row == 2);
  c.policy.action_reference_row = 1;
  CHECK_THROWS_WITH(Trainer(c, data), Catch::Contains("obs/phase is at row 2"));
  EpisodeDataset unnamed = data;
  unnamed.obs_key_dims.clear();
  c.policy.action_reference_row = -1;
  CHECK_THROWS_WITH(Trainer(c, unnamed), Catch::Contains("not split by key"));
}

TEST_CASE("A policy that predicts observations trains by inpainting and samples them") {
  const EpisodeDataset data = LoadRobomimicEpisodes(WriteDemos("joint.hdf5", 10, 40).string(), {"pos", "phase"});
  TrainingRunConfig c = SmallRun();
  c.policy.predict_obs = true;
  c.policy.obs_as_global_cond = false;
  Trainer trainer(c, data);
  REQUIRE(trainer.learner().network().shape().sample_dim() == (2 + 3) * 8);
  REQUIRE(trainer.learner().network().shape().cond_dim() == 0);
  const double before = trainer.ValidationLoss();
  const fs::path out = TempPath("joint_model.h5");
  trainer.Run(out.string());
  const double after = trainer.ValidationLoss();
  INFO("val before " << before << ", after " << after);
  CHECK(after < 0.5 * before);

  // The observed rows are no target: changing them in x0 changes no loss.
  Learner& learner = trainer.learner();
  Matrix obs = Matrix::Random(6, 4), x0 = Matrix::Random(40, 4).cwiseMax(-1.0f).cwiseMin(1.0f);
  Matrix other = x0;
  other.row(2) += Vector::Constant(4, 0.5f).transpose();       // step 0, observation row 0
  other.row(5 + 4) -= Vector::Constant(4, 0.25f).transpose();  // step 1, observation row 2
  Rng r1(9), r2(9);
  CHECK(learner.Loss(x0, obs, r1) == learner.Loss(other, obs, r2));
  Matrix predicted = x0;
  predicted.row(5 * 2 + 2) += Vector::Constant(4, 0.5f).transpose();  // step 2 is predicted
  Rng r3(9), r4(9);
  CHECK(learner.Loss(x0, obs, r3) != learner.Loss(predicted, obs, r4));

  // The written model samples trajectories whose observed steps are the observations and
  // returns their actions.
  const Policy policy = Policy::Load(out.string());
  const Eigen::MatrixXd hist = DemoHistory();
  const auto chunks = CheckSamplesNearDemos(policy, hist);
  const Matrix norm_obs = policy.NormalizeObs({hist});
  const Matrix traj = policy.SampleNormalized(norm_obs, {1});
  REQUIRE(traj.rows() == 40);
  for (int k = 0; k < 2; ++k) CHECK(traj.block(k * 5 + 2, 0, 3, 1) == norm_obs.block(k * 3, 0, 3, 1));
  CHECK(policy.ActionRows(traj).rows() == 16);
  CHECK((policy.UnnormalizeChunks(traj, {hist})[0] - chunks[0]).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("A resumed run continues exactly as the uninterrupted one") {
  const EpisodeDataset data = LoadRobomimicEpisodes(WriteDemos("resume.hdf5", 6, 30).string(), {"pos"});
  TrainingRunConfig c = SmallRun();
  c.policy.obs_keys = {"pos"};
  c.train.num_steps = 40;
  c.train.val_every = 0;
  Trainer straight(c, data);
  straight.Run("");

  Trainer first(c, data);
  for (int i = 0; i < 20; ++i) first.Step();
  const fs::path mid = TempPath("mid.h5");
  SaveCheckpoint(mid.string(), first.MakeCheckpoint());
  Trainer resumed(c, data);
  resumed.Resume(LoadCheckpoint(mid.string()));
  CHECK(resumed.step() == 20);
  resumed.Run("");
  CHECK(resumed.step() == 40);
  CHECK(resumed.learner().network().params() == straight.learner().network().params());
  CHECK(resumed.learner().ema().values() == straight.learner().ema().values());

  TrainingRunConfig other = c;
  other.policy.network.hidden_dim = 32;
  Trainer mismatch(other, data);
  CHECK_THROWS_AS(mismatch.Resume(LoadCheckpoint(mid.string())), CheckpointError);
}

TEST_CASE("Bad training input fails with a clear message") {
  const fs::path demos = WriteDemos("bad.hdf5", 3, 20);
  CHECK_THROWS_WITH(LoadRobomimicEpisodes(demos.string(), {"pos", "velocity"}),
                    Catch::Contains("no obs/velocity") && Catch::Contains("agent_pos, keypoint, phase, pos"));
  CHECK_THROWS_WITH(LoadRobomimicEpisodes(demos.string(), {}), Catch::Contains("obs_keys is empty"));
  CHECK_THROWS_AS(LoadRobomimicEpisodes(TempPath("absent.hdf5").string(), {"pos"}), DatasetError);
  const EpisodeDataset data = LoadRobomimicEpisodes(demos.string(), {"pos"});
  TrainingRunConfig c = SmallRun();
  c.policy.obs_dim = 5;
  CHECK_THROWS_WITH(Trainer(c, data), Catch::Contains("policy.obs_dim") && Catch::Contains("dataset has 2"));
  c = SmallRun();
  c.policy.horizon = 64;
  c.policy.action_horizon = 1;
  CHECK_THROWS_WITH(Trainer(c, data), Catch::Contains("no training windows"));
}

}  // namespace
}  // namespace sgad
