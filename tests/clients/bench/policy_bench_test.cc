// The benchmark helpers report consistent, well-formed figures (no timing assertions).

#include "clients/bench/policy_bench.h"

#include <catch2/catch.hpp>

#include "common/json/json.h"
#include "tests/support/test_policies.h"
#include "training/learner.h"

namespace sgad {
namespace {

PolicyConfig Small() { return testing::SmallPolicyConfig(testing::TinyPolicySpec("edm")); }

/// An untrained policy of Small() with unit normalizers.
Policy SmallPolicy() {
  const PolicyConfig c = Small();
  return Policy(c, Normalizer(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()),
                Normalizer(Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones()),
                MakeDenoiser<float>(c.network, ShapeOf(c), 0));
}

TEST_CASE("Sampling bench reports the scheduler's steps and a JSON line") {
  const Policy policy = SmallPolicy();
  const SamplingBench b = BenchmarkSampling(policy, 3, 5, 0);
  CHECK(b.scheduler == "edm");
  CHECK(b.steps == 18);
  CHECK(b.evaluations == 35);
  CHECK(b.batch == 3);
  CHECK(b.median_us > 0);
  CHECK(b.p99_us >= b.median_us);
  CHECK(b.gflops > 0);
  const Json json = ParseJsonLine(b.ToJson(), "sampling bench");
  CHECK(json.at("bench") == "policy");
  CHECK(json.at("scheduler") == "edm");
  CHECK(json.at("steps") == 18);
  CHECK(json.at("median_us").get<double>() == Approx(b.median_us).margin(0.05));
  CHECK(json.at("p99_us").get<double>() >= json.at("median_us").get<double>());
  CHECK(json.at("gflops").get<double>() > 0);
}

TEST_CASE("Sampling bench reports its fraction of the FMA peak measured in the same run") {
  const Policy policy = SmallPolicy();
  const PeakBench peak = BenchmarkFmaPeak();
  CHECK(peak.gflops > 0);
  CHECK(peak.accumulators >= 16);
  const Json peak_line = ParseJsonLine(peak.ToJson(), "fma_peak line");
  CHECK(peak_line.at("bench") == "fma_peak");
  CHECK(peak_line.at("isa") == peak.isa);
  const SamplingBench b = BenchmarkSampling(policy, 4, 3, 0, 2, peak.gflops);
  CHECK(b.threads == 2);
  CHECK(b.isa == peak.isa);
  CHECK(b.peak_fraction == Approx(b.gflops / (2 * peak.gflops)));
  const Json line = ParseJsonLine(b.ToJson(), "policy line");
  CHECK(line.at("peak_fraction").get<double>() == Approx(b.peak_fraction).margin(1e-4));
  CHECK(line.at("impl") == "sgad");
  CHECK_THROWS_WITH(BenchmarkSampling(policy, 0, 3, 0), Catch::Contains("must be >= 1"));
}

TEST_CASE("Training bench reports samples per second") {
  TrainConfig t;
  t.batch_size = 8;
  const TrainingBench b = BenchmarkTraining(Small(), t, 3);
  CHECK(b.batch == 8);
  CHECK(b.train_samples_per_s == Approx(8 * b.steps_per_s));
  const Json json = ParseJsonLine(b.ToJson(), "training bench");
  CHECK(json.at("bench") == "policy_train");
  CHECK(json.at("train_samples_per_s").get<double>() == Approx(b.train_samples_per_s).margin(0.05));
}

}  // namespace
}  // namespace sgad
