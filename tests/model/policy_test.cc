// Inference API: units, seeds, batching and scheduler switching.

#include "model/policy.h"

#include <omp.h>

#include <cmath>
#include <thread>

#include <catch2/catch.hpp>

#include "tests/support/test_policies.h"
#include "training/learner.h"

namespace sgad {
namespace {

/// A small untrained policy with non-trivial normalizers (A=2, H=4, O=3, To=2).
Policy MakePolicy(const std::string& scheduler = "ddim") {
  const PolicyConfig c = testing::SmallPolicyConfig(testing::TinyPolicySpec(scheduler));
  Normalizer obs(Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 10, 5));
  Normalizer act(Eigen::Vector2d(0, 100), Eigen::Vector2d(512, 200));
  return Policy(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), 3));
}

std::vector<Eigen::MatrixXd> Histories(int n) {
  std::vector<Eigen::MatrixXd> out;
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd h(3, 2);
    h << 0.1 * i, -0.2, 1.0 + i, 2.0, 5, 5;
    out.push_back(h);
  }
  return out;
}

TEST_CASE("Same seeds give the same chunks, in environment units") {
  const Policy policy = MakePolicy();
  const auto obs = Histories(4);
  const std::vector<uint64_t> seeds{1, 2, 3, 4};
  const auto a = policy.Sample(obs, seeds), b = policy.Sample(obs, seeds);
  REQUIRE(a.size() == 4);
  for (size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].rows() == 2);
    REQUIRE(a[i].cols() == 4);
    CHECK(a[i] == b[i]);
    // Clipped x0 keeps DDIM samples inside the normalized box, i.e. inside the limits.
    CHECK(a[i].row(0).minCoeff() >= -1e-3);
    CHECK(a[i].row(0).maxCoeff() <= 512 + 1e-3);
    CHECK(a[i].row(1).minCoeff() >= 100 - 1e-3);
    CHECK(a[i].row(1).maxCoeff() <= 200 + 1e-3);
  }
  const auto c = policy.Sample(obs, {9, 2, 3, 4});
  CHECK((c[0] - a[0]).cwiseAbs().maxCoeff() > 1e-3);
  CHECK(c[1] == a[1]);
}

TEST_CASE("Candidates of many clients run as one batch and match single requests") {
  const Policy policy = MakePolicy("edm");
  // 3 clients x 5 candidates in one call.
  std::vector<Eigen::MatrixXd> obs;
  std::vector<uint64_t> seeds;
  const auto clients = Histories(3);
  for (int c = 0; c < 3; ++c) {
    for (int n = 0; n < 5; ++n) {
      obs.push_back(clients[static_cast<size_t>(c)]);
      seeds.push_back(static_cast<uint64_t>(100 * c + n));
    }
  }
  const auto batched = policy.Sample(obs, seeds);
  for (size_t i : {0u, 7u, 14u}) {
    const auto single = policy.Sample({obs[i]}, {seeds[i]});
    CHECK(single[0] == batched[i]);
  }
}

TEST_CASE("A chunk is bit-identical whatever batch it is sampled in") {
  // Which clients' requests arrive together must not change any client's chunk, or
  // multi-client lockstep runs would not reproduce. Batch sizes cover the single-column
  // case, odd sizes and the size at which the pass is split over threads.
  for (const std::string scheduler : {"ddim", "edm", "flow"}) {
    CAPTURE(scheduler);
    const Policy policy = MakePolicy(scheduler);
    const auto histories = Histories(40);
    const auto alone = policy.Sample({histories[0]}, {77});
    for (size_t batch : {2u, 3u, 4u, 5u, 8u, 9u, 16u, 17u, 33u, 40u}) {
      // First, mid-batch and last position; one thread and two (a batch of 32 or more is
      // split across threads by columns).
      for (const size_t at : {size_t{0}, batch / 2, batch - 1}) {
        for (const int threads : {1, 2}) {
          CAPTURE(batch, at, threads);
          std::vector<Eigen::MatrixXd> obs(histories.begin(),
                                           histories.begin() + static_cast<long>(batch));
          std::vector<uint64_t> seeds(batch);
          for (size_t i = 0; i < batch; ++i) seeds[i] = 1000 + i;
          obs[at] = histories[0];
          seeds[at] = 77;
          omp_set_num_threads(threads);
          const auto batched = policy.Sample(obs, seeds);
          omp_set_num_threads(omp_get_num_procs());
          CHECK(batched[at] == alone[0]);
        }
      }
    }
  }
}

TEST_CASE("An inpainting policy's trajectories are bit-identical in any batch") {
  for (const std::string scheduler : {"ddpm", "ddim", "flow"}) {
    CAPTURE(scheduler);
    PolicyConfig c = testing::SmallPolicyConfig(testing::TinyPolicySpec(scheduler));
    c.predict_obs = true;
    c.obs_as_global_cond = false;
    Normalizer obs(Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 10, 5));
    Normalizer act(Eigen::Vector2d(0, 100), Eigen::Vector2d(512, 200));
    const Policy policy(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), 3));
    const auto histories = Histories(20);
    const Matrix norm = policy.NormalizeObs(histories);
    std::vector<uint64_t> seeds(20);
    for (size_t i = 0; i < seeds.size(); ++i) seeds[i] = 50 + i;
    const Matrix batched = policy.SampleNormalized(norm, seeds);
    REQUIRE(batched.rows() == 5 * 4);
    for (Eigen::Index b : {0, 9, 19}) {
      const Matrix alone = policy.SampleNormalized(norm.col(b), {seeds[static_cast<size_t>(b)]});
      CHECK(alone.col(0) == batched.col(b));
      // Observed steps are the (normalized) observations.
      CHECK(alone.block(2, 0, 3, 1) == norm.block(0, b, 3, 1));
      CHECK(alone.block(5 + 2, 0, 3, 1) == norm.block(3, b, 3, 1));
    }
    // A different observation changes the predicted steps: the network sees it.
    Matrix other = norm.col(0);
    other(0, 0) += 1.0f;
    CHECK(policy.SampleNormalized(other, {seeds[0]}).col(0).tail(10) != batched.col(0).tail(10));
  }
}

TEST_CASE("Normalization round-trips chunks and bad shapes are rejected") {
  const Policy policy = MakePolicy();
  Eigen::MatrixXd chunk(2, 4);
  chunk << 0, 128, 256, 512, 100, 125, 150, 200;
  const Matrix flat = policy.NormalizeChunks({chunk}, Histories(1));
  CHECK(flat(0, 0) == Approx(-1));
  CHECK(flat(1, 0) == Approx(-1));
  CHECK(flat(6, 0) == Approx(1));  // a=0, k=3
  CHECK((policy.UnnormalizeChunks(flat, Histories(1))[0] - chunk).cwiseAbs().maxCoeff() < 1e-3);
  CHECK_THROWS_AS(policy.NormalizeChunks({chunk}, {}), std::invalid_argument);
  CHECK_THROWS_AS(policy.UnnormalizeChunks(flat, Histories(2)), std::invalid_argument);
  CHECK_THROWS_AS(policy.Sample(Histories(2), {1}), std::invalid_argument);
  CHECK_THROWS_AS(policy.Sample({Eigen::MatrixXd::Zero(3, 3)}, {1}), std::invalid_argument);
}

TEST_CASE("A policy with relative actions serves its network's chunks offset by the reference") {
  // The same network and normalizers with absolute and with relative actions (the
  // reference: observation rows 0..1 at the last observed step).
  PolicyConfig c = testing::SmallPolicyConfig(testing::TinyPolicySpec("ddim"));
  c.obs_keys = {"effector", "phase"};
  Normalizer obs(Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 10, 5));
  Normalizer act(Eigen::Vector2d(-2, -3), Eigen::Vector2d(2, 3));
  const Policy absolute(c, obs, act, MakeDenoiser<float>(c.network, ShapeOf(c), 3));
  PolicyConfig rc = c;
  rc.action_reference = "effector";
  CHECK_THROWS_WITH(Policy(rc, obs, act, MakeDenoiser<float>(rc.network, ShapeOf(rc), 3)),
                    Catch::Contains("no resolved rows"));
  rc.action_reference_row = 0;
  rc.action_reference_dim = 2;
  const Policy relative(rc, obs, act, MakeDenoiser<float>(rc.network, ShapeOf(rc), 3));
  auto hist = Histories(3);
  hist[1](0, 1) = 0.7;  // the histories' references differ
  hist[2](1, 1) = 3.5;
  const std::vector<uint64_t> seeds = {4, 5, 6};
  const auto a = absolute.Sample(hist, seeds), r = relative.Sample(hist, seeds);
  for (size_t b = 0; b < hist.size(); ++b) {
    const Eigen::Vector2d ref = hist[b].col(1).head<2>();
    CHECK(((r[b].colwise() - ref) - a[b]).cwiseAbs().maxCoeff() < 1e-12);
  }
  // A prior in environment units is seen relative to its own history's reference.
  Eigen::MatrixXd chunk(2, 4);
  chunk << 0.5, 0.5, 1.0, 1.5, 4.0, 3.0, 2.0, 1.0;
  Eigen::MatrixXd shifted = chunk;
  shifted.colwise() -= hist[2].col(1).head<2>();
  CHECK((relative.NormalizeChunks({chunk}, {hist[2]}) - absolute.NormalizeChunks({shifted}, {hist[2]}))
            .cwiseAbs()
            .maxCoeff() < 1e-6);
  const Matrix flat = relative.NormalizeChunks({chunk, chunk}, {hist[0], hist[2]});
  CHECK(flat.col(0) != flat.col(1));
  const auto back = relative.UnnormalizeChunks(flat, {hist[0], hist[2]});
  CHECK((back[0] - chunk).cwiseAbs().maxCoeff() < 1e-5);
  CHECK((back[1] - chunk).cwiseAbs().maxCoeff() < 1e-5);
  CHECK_THROWS_WITH(relative.NormalizeChunks({chunk}, {Eigen::MatrixXd::Zero(3, 3)}),
                    Catch::Contains("observation history 0 is 3 x 3, expected 3 x 2"));
}

TEST_CASE("A DDPM-trained policy can sample with DDIM but not with flow matching") {
  Policy policy = MakePolicy("ddpm");
  SchedulerConfig ddim;
  ddim.type = "ddim";
  ddim.diffusion.ddim_steps = 5;
  policy.SetScheduler(ddim);
  CHECK(policy.scheduler().name() == "ddim");
  CHECK(policy.scheduler().num_steps() == 5);
  SchedulerConfig flow;
  flow.type = "flow";
  CHECK_THROWS_AS(policy.SetScheduler(flow), std::invalid_argument);
}

TEST_CASE("Warm start from a prior chunk given in environment units") {
  const Policy policy = MakePolicy("flow");
  Eigen::MatrixXd prior(2, 4);
  prior << 10, 20, 30, 40, 150, 150, 150, 150;
  const Matrix init = policy.NormalizeChunks({prior}, Histories(1));
  SampleOptions opts;
  opts.initial = &init;
  opts.first_step = policy.scheduler().num_steps() - 1;
  opts.noise_initial = false;
  const auto out = policy.Sample(Histories(1), {5}, opts);
  // One Euler step of 1/10 from the prior: it moves, but stays close.
  const double moved = (out[0] - prior).cwiseAbs().maxCoeff();
  CHECK(moved > 0);
  CHECK(moved < 0.35 * 512);
}

/// `n` PushT observation histories (20 x 2) spread over the normalizer's range.
std::vector<Eigen::MatrixXd> PushTHistories(const Policy& policy, int n) {
  const Eigen::VectorXd lo = policy.obs_normalizer().min(), hi = policy.obs_normalizer().max();
  std::vector<Eigen::MatrixXd> out;
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd h(lo.size(), 2);
    for (Eigen::Index r = 0; r < lo.size(); ++r) {
      for (int k = 0; k < 2; ++k) {
        const double u = 0.5 + 0.45 * std::sin(1.7 * i + 0.31 * static_cast<double>(r) + 0.9 * k);
        h(r, k) = lo(r) + u * (hi(r) - lo(r));
      }
    }
    out.push_back(h);
  }
  return out;
}

TEST_CASE("One and two threads give bitwise-equal chunks for DDPM and DDIM at odd batch sizes") {
  // The committed PushT model (its layers are wide enough that a shard's columns run the
  // padded edge blocks of the kernels), sampled at batch sizes that split into unequal,
  // odd shards. With two threads the whole run is split (hook-free sampling), so every
  // network evaluation of it counts as parallel.
  Policy policy = Policy::Load(SGAD_SOURCE_DIR "/models/pusht_strong.h5");
  const auto histories = PushTHistories(policy, 49);
  const int before = omp_get_max_threads();
  for (const std::string scheduler : {"ddpm", "ddim"}) {
    SchedulerConfig sc = policy.config().scheduler;
    sc.type = scheduler;
    policy.SetScheduler(sc);
    for (const size_t batch : {17u, 25u, 33u, 49u}) {
      CAPTURE(scheduler, batch);
      const std::vector<Eigen::MatrixXd> obs(histories.begin(), histories.begin() + static_cast<long>(batch));
      std::vector<uint64_t> seeds(batch);
      for (size_t i = 0; i < batch; ++i) seeds[i] = 500 + 7 * i;
      omp_set_num_threads(1);
      const int64_t p0 = policy.parallel_evaluations();
      const auto one = policy.Sample(obs, seeds);
      CHECK(policy.parallel_evaluations() == p0);
      omp_set_num_threads(2);
      const auto two = policy.Sample(obs, seeds);
      CHECK(policy.parallel_evaluations() == p0 + policy.scheduler().evaluations());
      omp_set_num_threads(before);
      REQUIRE(one.size() == batch);
      REQUIRE(two.size() == batch);
      for (size_t i = 0; i < batch; ++i) {
        CAPTURE(i);
        CHECK(one[i] == two[i]);  // bitwise
      }
      // The last column of the larger shard is what a batch of one gives.
      const auto alone = policy.Sample({obs[batch - 1]}, {seeds[batch - 1]});
      CHECK(alone[0] == two[batch - 1]);
    }
  }
  omp_set_num_threads(before);
}

TEST_CASE("A warm-started run split across two threads gives the bits of one thread") {
  // Batches of 9 to 15 split only as whole runs; a warm start's initial sample, its first
  // step and its noising must be sliced with the columns. Checked for every scheduler
  // type, noised and not, and a malformed start is refused alike on one and two threads.
  const int before = omp_get_max_threads();
  for (const std::string scheduler : {"ddim", "edm", "flow"}) {
    const Policy policy = MakePolicy(scheduler);
    for (const bool noise : {false, true}) {
      for (const size_t batch : {9u, 12u, 15u}) {
        CAPTURE(scheduler, noise, batch);
        const auto obs = Histories(static_cast<int>(batch));
        std::vector<uint64_t> seeds(batch);
        std::vector<Eigen::MatrixXd> priors;
        for (size_t i = 0; i < batch; ++i) {
          seeds[i] = 900 + 3 * i;
          Eigen::MatrixXd prior(2, 4);
          prior << 10 + i, 20, 30, 40, 150, 150 - i, 150, 150;
          priors.push_back(prior);
        }
        const Matrix init = policy.NormalizeChunks(priors, Histories(static_cast<int>(batch)));
        SampleOptions opts;
        opts.initial = &init;
        opts.first_step = policy.scheduler().num_steps() / 2;
        opts.noise_initial = noise;
        omp_set_num_threads(1);
        const auto one = policy.Sample(obs, seeds, opts);
        omp_set_num_threads(2);
        const int64_t p0 = policy.parallel_evaluations();
        const auto two = policy.Sample(obs, seeds, opts);
        CHECK(policy.parallel_evaluations() > p0);
        omp_set_num_threads(before);
        REQUIRE(one.size() == batch);
        for (size_t i = 0; i < batch; ++i) CHECK(one[i] == two[i]);  // bitwise
      }
    }
    const Matrix wrong = Matrix::Zero(3, 12);
    SampleOptions bad;
    bad.initial = &wrong;
    std::vector<uint64_t> seeds(12, 1);
    for (const int threads : {1, 2}) {
      CAPTURE(scheduler, threads);
      omp_set_num_threads(threads);
      CHECK_THROWS_WITH(policy.Sample(Histories(12), seeds, bad), Catch::Contains("initial sample is 3 x 12"));
      omp_set_num_threads(before);
    }
  }
}

TEST_CASE("Callers sampling one policy at once get the bits of one caller and never wait forever") {
  // Two threads with a budget of two each race for the policy's pool: each evaluation
  // runs on the pool or, when the other caller holds it, on the caller alone.
  const Policy policy = testing::SmallUntrainedPolicy("ddpm", 5);
  const auto obs = Histories(33);
  std::vector<uint64_t> seeds(33);
  for (size_t i = 0; i < seeds.size(); ++i) seeds[i] = 40 + i;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto reference = policy.Sample(obs, seeds);
  omp_set_num_threads(before);
  const int64_t p0 = policy.parallel_evaluations();
  constexpr int kRepeats = 5;
  std::vector<std::vector<std::vector<Eigen::MatrixXd>>> got(2);
  std::vector<std::thread> callers;
  for (int t = 0; t < 2; ++t) {
    callers.emplace_back([&, t] {
      omp_set_num_threads(2);
      for (int r = 0; r < kRepeats; ++r) got[static_cast<size_t>(t)].push_back(policy.Sample(obs, seeds));
    });
  }
  for (std::thread& c : callers) c.join();
  for (const auto& runs : got) {
    REQUIRE(runs.size() == kRepeats);
    for (const auto& chunks : runs) {
      REQUIRE(chunks.size() == reference.size());
      for (size_t i = 0; i < chunks.size(); ++i) CHECK(chunks[i] == reference[i]);
    }
  }
  CHECK(policy.parallel_evaluations() > p0);
  CHECK(policy.parallel_evaluations() <= p0 + 2 * kRepeats * policy.scheduler().evaluations());
}

}  // namespace
}  // namespace sgad
