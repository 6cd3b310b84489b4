// Residual MLP denoiser: gradient checks of the whole network and of the full training
// loss of every scheduler (double precision), batching and layout.

#include "model/mlp_denoiser.h"

#include <catch2/catch.hpp>

#include "training/loss.h"
#include "model/scheduler.h"
#include "tests/support/gradcheck.h"

namespace sgad {
namespace {

using testing::MaxRelativeError;
using testing::RandomMatrix;
using testing::SampleIndices;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

NetworkConfig SmallNet() {
  NetworkConfig c;
  c.hidden_dim = 12;
  c.num_blocks = 2;
  c.time_embed_dim = 6;
  return c;
}

const DenoiserShape kShape{2, 3, 3, 2};  // A=2, H=3, O=3, To=2

/// Coordinates to check: up to `per_tensor` from every tensor, so every layer is covered.
std::vector<Eigen::Index> EveryTensor(const ParameterLayout& layout, int per_tensor, Rng& rng) {
  std::vector<Eigen::Index> out;
  for (const TensorSpec& t : layout.tensors()) {
    for (Eigen::Index i : SampleIndices(t.size(), per_tensor, rng)) out.push_back(t.offset + i);
  }
  return out;
}

TEST_CASE("Residual MLP has the documented tensors") {
  ResidualMlpDenoiser<float> net(SmallNet(), kShape, 1);
  std::vector<std::string> names;
  for (const TensorSpec& t : net.layout().tensors()) names.push_back(t.name);
  CHECK(names == std::vector<std::string>{
                     "time/fc1/weight", "time/fc1/bias", "time/fc2/weight", "time/fc2/bias",
                     "input/weight", "input/bias",
                     "blocks/0/fc1/weight", "blocks/0/fc1/bias", "blocks/0/film/weight",
                     "blocks/0/film/bias", "blocks/0/fc2/weight", "blocks/0/fc2/bias",
                     "blocks/1/fc1/weight", "blocks/1/fc1/bias", "blocks/1/film/weight",
                     "blocks/1/film/bias", "blocks/1/fc2/weight", "blocks/1/fc2/bias",
                     "output/weight", "output/bias"});
  const TensorSpec& film = net.layout().tensor(8);
  CHECK(film.rows == 24);           // 2 * hidden
  CHECK(film.cols == 6 + 3 * 2);    // time embedding + O * To
  CHECK(net.params().size() == net.layout().size());
  const int64_t e = 6, w = 12, c = 12;
  CHECK(net.MultiplyAddsPerSample() == e * 4 * e + 4 * e * e + 6 * w + 2 * (w * w + c * 2 * w + w * w) + w * 6);
}

TEST_CASE("Residual MLP gradients w.r.t. every tensor and the input match finite differences") {
  Rng rng(7);
  ResidualMlpDenoiser<double> net(SmallNet(), kShape, 3);
  const Mat x = RandomMatrix(6, 5, rng), obs = RandomMatrix(6, 5, rng), r = RandomMatrix(6, 5, rng);
  Vec level(5);
  level << 0, 3, 17, 42, 99;
  auto tape = net.NewTape();
  Mat out;
  net.Forward(x, obs, level, &out, tape.get());
  Vec grad = Vec::Zero(net.layout().size());
  Mat dx;
  net.Backward(tape.get(), r, &grad, &dx);

  ResidualMlpDenoiser<double> probe = net;
  const auto loss_p = [&](const Vec& p) {
    probe.mutable_params() = p;
    Mat o;
    probe.Forward(x, obs, level, &o, nullptr);
    return (o.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss_p, net.params(), grad, EveryTensor(net.layout(), 40, rng)) < 1e-4);

  const auto loss_x = [&](const Vec& xv) {
    Mat o;
    net.Forward(Eigen::Map<const Mat>(xv.data(), 6, 5), obs, level, &o, nullptr);
    return (o.array() * r.array()).sum();
  };
  const Vec xflat = Eigen::Map<const Vec>(x.data(), x.size());
  const Vec dxflat = Eigen::Map<const Vec>(dx.data(), dx.size());
  CHECK(MaxRelativeError(loss_x, xflat, dxflat, SampleIndices(x.size(), 1000, rng)) < 1e-4);
}

TEST_CASE("Full training loss gradient matches finite differences for every scheduler") {
  for (const std::string type : {"ddpm", "ddim", "edm", "flow"}) {
    SECTION(type) {
      SchedulerConfig sc;
      sc.type = type;
      const auto scheduler = MakeScheduler(sc);
      Rng rng(11);
      const Matrix x0 = RandomMatrix(6, 8, rng, 0.5).cast<float>();
      TrainingBatch batch;
      scheduler->MakeTrainingBatch(x0, rng, &batch);
      const Mat input = batch.input.cast<double>(), target = batch.target.cast<double>();
      const Vec level = batch.level.cast<double>(), weight = batch.weight.cast<double>();
      const Mat obs = RandomMatrix(6, 8, rng);

      ResidualMlpDenoiser<double> net(SmallNet(), kShape, 5);
      auto tape = net.NewTape();
      Mat out, dout;
      net.Forward(input, obs, level, &out, tape.get());
      const double loss = WeightedMseLoss<double>(out, target, weight, 8, &dout);
      CHECK(loss > 0);
      Vec grad = Vec::Zero(net.layout().size());
      net.Backward(tape.get(), dout, &grad, nullptr);

      ResidualMlpDenoiser<double> probe = net;
      const auto loss_p = [&](const Vec& p) {
        probe.mutable_params() = p;
        Mat o, d;
        probe.Forward(input, obs, level, &o, nullptr);
        return WeightedMseLoss<double>(o, target, weight, 8, &d);
      };
      CHECK(MaxRelativeError(loss_p, net.params(), grad, EveryTensor(net.layout(), 25, rng)) < 1e-4);
    }
  }
}

TEST_CASE("Weighted MSE is the weighted batch mean and shards add up") {
  Rng rng(5);
  const Mat pred = RandomMatrix(3, 4, rng), target = RandomMatrix(3, 4, rng);
  Vec w(4);
  w << 1, 2, 0.5, 0;
  Mat d, d1, d2;
  const double full = WeightedMseLoss<double>(pred, target, w, 4, &d);
  double expected = 0;
  for (int b = 0; b < 4; ++b) expected += w[b] * (pred.col(b) - target.col(b)).squaredNorm() / 3.0;
  CHECK(full == Approx(expected / 4));
  const double a = WeightedMseLoss<double>(pred.leftCols(2), target.leftCols(2), w.head(2), 4, &d1);
  const double b = WeightedMseLoss<double>(pred.rightCols(2), target.rightCols(2), w.tail(2), 4, &d2);
  CHECK(a + b == Approx(full));
  CHECK((d.leftCols(2) - d1).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("Batched forward equals per-sample forward (columns are independent)") {
  Rng rng(9);
  ResidualMlpDenoiser<float> net(SmallNet(), kShape, 2);
  const Matrix x = RandomMatrix(6, 10, rng).cast<float>(), obs = RandomMatrix(6, 10, rng).cast<float>();
  Vector level = Vector::LinSpaced(10, 0, 90);
  Matrix out;
  net.Forward(x, obs, level, &out, nullptr);
  for (Eigen::Index b = 0; b < 10; ++b) {
    Matrix one;
    net.Forward(x.col(b), obs.col(b), level.segment(b, 1), &one, nullptr);
    CHECK((one - out.col(b)).cwiseAbs().maxCoeff() < 1e-5f);
  }
  Matrix wrong = Matrix::Zero(5, 10);
  CHECK_THROWS_AS(net.Forward(wrong, obs, level, &out, nullptr), std::invalid_argument);
}

TEST_CASE("Same seed gives the same initial weights, another seed does not") {
  ResidualMlpDenoiser<float> a(SmallNet(), kShape, 4), b(SmallNet(), kShape, 4), c(SmallNet(), kShape, 5);
  CHECK(a.params() == b.params());
  CHECK(a.params() != c.params());
  CHECK_THROWS_AS(MakeDenoiser<float>(NetworkConfig{"unet", 8, 1, 4}, kShape, 0), std::invalid_argument);
}

}  // namespace
}  // namespace sgad
