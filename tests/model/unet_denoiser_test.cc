// Layers of the temporal U-Net denoiser: per-layer gradient checks (double precision)
// and convolution values.

#include "model/conv_layers.h"

#include <catch2/catch.hpp>

#include "tests/support/gradcheck.h"

namespace sgad {
namespace {

using testing::MaxRelativeError;
using testing::RandomMatrix;
using testing::SampleIndices;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

constexpr double kTol = 1e-4;

Vec Flat(const Mat& m) { return Eigen::Map<const Vec>(m.data(), m.size()); }

// ---- layers ---------------------------------------------------------------------------

TEST_CASE("Conv1d computes the documented sum and its gradients match finite differences") {
  struct Case { int k, stride; };
  for (const Case cs : {Case{1, 1}, Case{3, 1}, Case{5, 1}, Case{3, 2}, Case{1, 2}, Case{5, 2}}) {
    CAPTURE(cs.k, cs.stride);
    const int cin = 3, cout = 4, len = 7, batch = 3, pad = cs.k / 2;
    Rng rng(10 + cs.k * 3 + cs.stride);
    ParameterLayout layout;
    Conv1d<double> conv(&layout, "conv", cin, cout, cs.k, cs.stride, pad);
    Vec params = Vec::Zero(layout.size());
    conv.Init(layout, params, rng);
    const int lout = conv.OutLength(len);
    REQUIRE(lout == (len + 2 * pad - cs.k) / cs.stride + 1);
    const Mat x = RandomMatrix(cin, len * batch, rng), r = RandomMatrix(cout, lout * batch, rng);
    Mat col, dcol, y;
    conv.Forward(layout, params, x, len, &col, &y);
    REQUIRE(y.rows() == cout);
    REQUIRE(y.cols() == lout * batch);
    // Against the direct sum over taps, zero outside each sample.
    const Mat w = TensorView(params, layout.tensor(0));
    const Vec bias = TensorView(params, layout.tensor(1)).col(0);
    double worst = 0;
    for (int b = 0; b < batch; ++b) {
      for (int o = 0; o < lout; ++o) {
        for (int co = 0; co < cout; ++co) {
          double s = bias[co];
          for (int j = 0; j < cs.k; ++j) {
            const int src = o * cs.stride + j - pad;
            if (src < 0 || src >= len) continue;
            for (int c = 0; c < cin; ++c) s += w(co, j * cin + c) * x(c, b * len + src);
          }
          worst = std::max(worst, std::abs(s - y(co, b * lout + o)));
        }
      }
    }
    CHECK(worst < 1e-12);

    Vec grad = Vec::Zero(layout.size());
    Mat dx;
    conv.Backward(layout, params, x, len, r, &col, &dcol, &grad, &dx);
    const auto run = [&](const Vec& p, const Mat& xx) {
      Mat c2, out;
      conv.Forward(layout, p, xx, len, &c2, &out);
      return (out.array() * r.array()).sum();
    };
    CHECK(MaxRelativeError([&](const Vec& p) { return run(p, x); }, params, grad,
                           SampleIndices(params.size(), 1000, rng)) < kTol);
    CHECK(MaxRelativeError([&](const Vec& v) { return run(params, Eigen::Map<const Mat>(v.data(), cin, len * batch)); },
                           Flat(x), Flat(dx), SampleIndices(x.size(), 1000, rng)) < kTol);
  }
}

TEST_CASE("Conv1d in float matches double and refuses a wrong input") {
  Rng rng(3);
  ParameterLayout layout;
  Conv1d<float> conv(&layout, "conv", 3, 5, 3, 2, 1);
  Vector params = Vector::Zero(layout.size());
  conv.Init(layout, params, rng);
  const Mat x = RandomMatrix(3, 8 * 2, rng);
  Matrix col, y, dcol, dx;
  conv.Forward(layout, params, x.cast<float>(), 8, &col, &y);
  Conv1d<double> convd;
  {
    ParameterLayout ld;
    convd = Conv1d<double>(&ld, "conv", 3, 5, 3, 2, 1);
    Mat cold, yd;
    const Vec pd = params.cast<double>();
    convd.Forward(ld, pd, x, 8, &cold, &yd);
    CHECK((y.cast<double>() - yd).cwiseAbs().maxCoeff() < 1e-5);
    // Backward in float against double.
    const Mat r = RandomMatrix(5, 4 * 2, rng);
    Vector g = Vector::Zero(layout.size());
    Vec gd = Vec::Zero(ld.size());
    Mat dxd, dcold;
    conv.Backward(layout, params, x.cast<float>(), 8, r.cast<float>(), &col, &dcol, &g, &dx);
    convd.Backward(ld, pd, x, 8, r, &cold, &dcold, &gd, &dxd);
    CHECK((g.cast<double>() - gd).cwiseAbs().maxCoeff() < 1e-4);
    CHECK((dx.cast<double>() - dxd).cwiseAbs().maxCoeff() < 1e-5);
  }
  const Matrix wrong = Matrix::Zero(2, 16);
  CHECK_THROWS_WITH(conv.Forward(layout, params, wrong, 8, &col, &y), Catch::Contains("expected 3"));
  CHECK_THROWS_WITH(conv.Forward(layout, params, x.cast<float>(), 7, &col, &y),
                    Catch::Contains("not a whole number of samples"));
}

TEST_CASE("GroupNorm normalizes each sample's groups and its gradients match finite differences") {
  Rng rng(5);
  const int channels = 6, groups = 3, len = 5, batch = 3;
  ParameterLayout layout;
  GroupNorm<double> norm(&layout, "norm", channels, groups);
  Vec params = Vec::Zero(layout.size());
  norm.Init(layout, params, rng);
  CHECK(TensorView(params, layout.tensor(0)).isOnes());
  CHECK(TensorView(params, layout.tensor(1)).isZero());
  Mat x = RandomMatrix(channels, len * batch, rng, 2.0);
  x.array() += 3.0;
  typename GroupNorm<double>::Cache cache;
  Mat y;
  norm.Forward(layout, params, x, len, &y, &cache);
  for (int b = 0; b < batch; ++b) {
    for (int g = 0; g < groups; ++g) {
      const Mat blk = y.block(2 * g, b * len, 2, len);
      const double mean = blk.mean();
      const double var = (blk.array() - mean).square().mean();
      CHECK(std::abs(mean) < 1e-12);
      const Mat xb = x.block(2 * g, b * len, 2, len);
      const double xvar = (xb.array() - xb.mean()).square().mean();
      CHECK(var == Approx(xvar / (xvar + 1e-5)).epsilon(1e-10));
    }
  }
  // Non-trivial gamma and beta for the gradient check.
  params = RandomMatrix(params.size(), 1, rng);
  const Mat r = RandomMatrix(channels, len * batch, rng);
  norm.Forward(layout, params, x, len, &y, &cache);
  Vec grad = Vec::Zero(layout.size());
  Mat dx;
  norm.Backward(layout, params, len, cache, r, &grad, &dx);
  const auto run = [&](const Vec& p, const Mat& xx) {
    typename GroupNorm<double>::Cache c;
    Mat out;
    norm.Forward(layout, p, xx, len, &out, &c);
    return (out.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError([&](const Vec& p) { return run(p, x); }, params, grad,
                         SampleIndices(params.size(), 1000, rng)) < kTol);
  CHECK(MaxRelativeError([&](const Vec& v) { return run(params, Eigen::Map<const Mat>(v.data(), channels, len * batch)); },
                         Flat(x), Flat(dx), SampleIndices(x.size(), 1000, rng)) < kTol);
  ParameterLayout bad;
  CHECK_THROWS_WITH(GroupNorm<double>(&bad, "n", 6, 4), Catch::Contains("4 groups do not divide 6"));
}

TEST_CASE("Nearest upsampling repeats each position and its gradient matches finite differences") {
  Rng rng(6);
  const Mat x = RandomMatrix(3, 4 * 2, rng), r = RandomMatrix(3, 8 * 2, rng);
  Mat y, dx;
  UpsampleNearest2Forward<double>(x, 4, &y);
  REQUIRE(y.cols() == 16);
  CHECK(y.col(8 + 5) == x.col(4 + 2));
  CHECK(y.col(8 + 4) == x.col(4 + 2));
  UpsampleNearest2Backward<double>(r, 4, &dx);
  const auto loss = [&](const Vec& v) {
    Mat out;
    UpsampleNearest2Forward<double>(Eigen::Map<const Mat>(v.data(), 3, 8), 4, &out);
    return (out.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss, Flat(x), Flat(dx), SampleIndices(x.size(), 1000, rng)) < kTol);
}

TEST_CASE("Conditional residual block gradients match finite differences") {
  for (const int cin : {3, 4}) {  // with a residual 1-wide conv, and the identity
    CAPTURE(cin);
    Rng rng(7 + cin);
    const int cout = 4, cond_dim = 5, len = 6, batch = 3;
    ParameterLayout layout;
    ConditionalResidualBlock<double> block(&layout, "res", cin, cout, cond_dim, 3, 2);
    Vec params = Vec::Zero(layout.size());
    block.Init(layout, params, rng);
    params += 0.3 * RandomMatrix(params.size(), 1, rng);  // move gamma/beta off 1/0
    CHECK((layout.tensors().back().name == "res/residual/bias") == (cin != cout));
    const Mat x = RandomMatrix(cin, len * batch, rng), cond = RandomMatrix(cond_dim, batch, rng);
    const Mat r = RandomMatrix(cout, len * batch, rng);
    typename ConditionalResidualBlock<double>::Cache cache;
    Mat col, dcol, y, dx, dcond = Mat::Zero(cond_dim, batch);
    block.Forward(layout, params, x, len, cond, &col, &y, &cache);
    Vec grad = Vec::Zero(layout.size());
    block.Backward(layout, params, x, len, cond, &cache, r, &col, &dcol, &grad, &dx, &dcond);
    const auto run = [&](const Vec& p, const Mat& xx, const Mat& cc) {
      typename ConditionalResidualBlock<double>::Cache c;
      Mat c2, out;
      block.Forward(layout, p, xx, len, cc, &c2, &out, &c);
      return (out.array() * r.array()).sum();
    };
    CHECK(MaxRelativeError([&](const Vec& p) { return run(p, x, cond); }, params, grad,
                           SampleIndices(params.size(), 1000, rng)) < kTol);
    CHECK(MaxRelativeError([&](const Vec& v) { return run(params, Eigen::Map<const Mat>(v.data(), cin, len * batch), cond); },
                           Flat(x), Flat(dx), SampleIndices(x.size(), 1000, rng)) < kTol);
    CHECK(MaxRelativeError([&](const Vec& v) { return run(params, x, Eigen::Map<const Mat>(v.data(), cond_dim, batch)); },
                           Flat(cond), Flat(dcond), SampleIndices(cond.size(), 1000, rng)) < kTol);
  }
}

}  // namespace
}  // namespace sgad
