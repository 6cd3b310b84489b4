// Per-layer finite-difference gradient checks (double precision) and layer values.

#include "model/layers.h"

#include <catch2/catch.hpp>

#include "model/mlp_denoiser.h"
#include "tests/support/gradcheck.h"

namespace sgad {
namespace {

using testing::MaxRelativeError;
using testing::RandomMatrix;
using testing::SampleIndices;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

constexpr double kTol = 1e-4;

TEST_CASE("Linear forward is W x + b and its gradients match finite differences") {
  Rng rng(1);
  ParameterLayout layout;
  Linear<double> fc(&layout, "fc", 5, 4);
  Vec params = Vec::Zero(layout.size());
  fc.Init(layout, params, rng);
  const Mat x = RandomMatrix(5, 7, rng), r = RandomMatrix(4, 7, rng);

  Mat y;
  fc.Forward(layout, params, x, &y);
  const Mat w = TensorView(params, layout.tensor(0));
  const Vec b = TensorView(params, layout.tensor(1)).col(0);
  CHECK((y - ((w * x).colwise() + b)).cwiseAbs().maxCoeff() < 1e-12);

  Vec grad = Vec::Zero(layout.size());
  Mat dx;
  fc.Backward(layout, params, x, r, &grad, &dx);
  const auto loss_p = [&](const Vec& p) {
    Mat out;
    fc.Forward(layout, p, x, &out);
    return (out.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss_p, params, grad, SampleIndices(params.size(), 1000, rng)) < kTol);
  const auto loss_x = [&](const Vec& xv) {
    Mat out;
    fc.Forward(layout, params, Eigen::Map<const Mat>(xv.data(), 5, 7), &out);
    return (out.array() * r.array()).sum();
  };
  const Vec xflat = Eigen::Map<const Vec>(x.data(), x.size());
  const Vec dxflat = Eigen::Map<const Vec>(dx.data(), dx.size());
  CHECK(MaxRelativeError(loss_x, xflat, dxflat, SampleIndices(x.size(), 1000, rng)) < kTol);
}

TEST_CASE("Mish matches x*tanh(softplus(x)) and its gradient matches finite differences") {
  Rng rng(2);
  Mat x = RandomMatrix(6, 5, rng, 3.0);
  x(0, 0) = 25.0;  // the capped branch
  x(1, 0) = -30.0;
  Mat y;
  MishForward<double>(x, &y);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double v = x.data()[i];
    const double expected = v * std::tanh(std::log1p(std::exp(v)));
    CHECK(std::abs(y.data()[i] - expected) < 1e-12 * std::max(1.0, std::abs(v)));
  }
  const Mat r = RandomMatrix(6, 5, rng);
  Mat dx;
  MishBackward<double>(x, r, &dx);
  const auto loss = [&](const Vec& xv) {
    Mat out;
    MishForward<double>(Eigen::Map<const Mat>(xv.data(), 6, 5), &out);
    return (out.array() * r.array()).sum();
  };
  const Vec xflat = Eigen::Map<const Vec>(x.data(), x.size());
  const Vec dxflat = Eigen::Map<const Vec>(dx.data(), dx.size());
  std::vector<Eigen::Index> idx = SampleIndices(x.size(), 1000, rng);
  CHECK(MaxRelativeError(loss, xflat, dxflat, idx) < kTol);
}

TEST_CASE("FiLM gradients w.r.t. the features and the modulation match finite differences") {
  Rng rng(3);
  const Mat h = RandomMatrix(4, 3, rng), film = RandomMatrix(8, 3, rng), r = RandomMatrix(4, 3, rng);
  Mat y, dh, dfilm;
  FilmForward<double>(h, film, &y);
  CHECK(std::abs(y(1, 2) - ((1 + film(1, 2)) * h(1, 2) + film(5, 2))) < 1e-12);
  FilmBackward<double>(h, film, r, &dh, &dfilm);
  // Check both inputs at once: theta = [h; film] flattened.
  Vec theta(h.size() + film.size()), analytic(theta.size());
  theta << Eigen::Map<const Vec>(h.data(), h.size()), Eigen::Map<const Vec>(film.data(), film.size());
  analytic << Eigen::Map<const Vec>(dh.data(), dh.size()), Eigen::Map<const Vec>(dfilm.data(), dfilm.size());
  const auto loss = [&](const Vec& t) {
    Mat out;
    FilmForward<double>(Eigen::Map<const Mat>(t.data(), 4, 3),
                        Eigen::Map<const Mat>(t.data() + h.size(), 8, 3), &out);
    return (out.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss, theta, analytic, SampleIndices(theta.size(), 1000, rng)) < kTol);
}

TEST_CASE("Sinusoidal embedding matches Diffusion Policy's SinusoidalPosEmb") {
  Vec level(2);
  level << 0.0, 37.0;
  Mat emb;
  SinusoidalEmbedding<double>(level, 8, &emb);
  REQUIRE(emb.rows() == 8);
  REQUIRE(emb.cols() == 2);
  for (int i = 0; i < 4; ++i) {
    const double f = std::exp(-std::log(10000.0) * i / 3.0);
    CHECK(emb(i, 0) == Approx(0.0).margin(1e-12));
    CHECK(emb(4 + i, 0) == Approx(1.0));
    CHECK(emb(i, 1) == Approx(std::sin(37.0 * f)).margin(1e-12));
    CHECK(emb(4 + i, 1) == Approx(std::cos(37.0 * f)).margin(1e-12));
  }
}

TEST_CASE("FiLM residual block gradients match finite differences") {
  Rng rng(4);
  ParameterLayout layout;
  FilmResidualBlock<double> block(&layout, "block", 6, 5);
  Vec params = Vec::Zero(layout.size());
  block.Init(layout, params, rng);
  const Mat h = RandomMatrix(6, 4, rng), cond = RandomMatrix(5, 4, rng), r = RandomMatrix(6, 4, rng);
  typename FilmResidualBlock<double>::Cache cache;
  Mat y, dh, dcond = Mat::Zero(5, 4);
  block.Forward(layout, params, h, cond, &y, &cache);
  Vec grad = Vec::Zero(layout.size());
  block.Backward(layout, params, h, cond, &cache, r, &grad, &dh, &dcond);

  const auto run = [&](const Vec& p, const Mat& hh, const Mat& cc) {
    typename FilmResidualBlock<double>::Cache c;
    Mat out;
    block.Forward(layout, p, hh, cc, &out, &c);
    return (out.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError([&](const Vec& p) { return run(p, h, cond); }, params, grad,
                         SampleIndices(params.size(), 1000, rng)) < kTol);
  const Vec hflat = Eigen::Map<const Vec>(h.data(), h.size());
  const Vec dhflat = Eigen::Map<const Vec>(dh.data(), dh.size());
  CHECK(MaxRelativeError([&](const Vec& v) { return run(params, Eigen::Map<const Mat>(v.data(), 6, 4), cond); },
                         hflat, dhflat, SampleIndices(h.size(), 1000, rng)) < kTol);
  const Vec cflat = Eigen::Map<const Vec>(cond.data(), cond.size());
  const Vec dcflat = Eigen::Map<const Vec>(dcond.data(), dcond.size());
  CHECK(MaxRelativeError([&](const Vec& v) { return run(params, h, Eigen::Map<const Mat>(v.data(), 5, 4)); },
                         cflat, dcflat, SampleIndices(cond.size(), 1000, rng)) < kTol);
}

}  // namespace
}  // namespace sgad
