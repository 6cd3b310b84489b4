// Temporal U-Net denoiser and its layers: per-layer and whole-network gradient checks
// (double precision), convolution values, float against double, batch invariance,
// multiply-add and parameter counts, config validation, a short training run,
// checkpoints and threaded sampling.

#include "model/unet_denoiser.h"

#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>
#include <hdf5.h>

#include "common/hdf5/hdf5.h"
#include "model/checkpoint.h"
#include "model/policy.h"
#include "tests/support/gradcheck.h"
#include "tests/support/temp_path.h"
#include "tests/support/toy_demos.h"
#include "training/demo_loader.h"
#include "training/trainer.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;
using testing::MaxRelativeError;
using testing::RandomMatrix;
using testing::SampleIndices;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

constexpr double kTol = 1e-4;

Vec Flat(const Mat& m) { return Eigen::Map<const Vec>(m.data(), m.size()); }

/// The tiny network of the whole-network checks: down_dims [4, 8], 2 groups.
NetworkConfig TinyUnet(int kernel = 3) {
  NetworkConfig c;
  c.type = "unet1d";
  c.time_embed_dim = 6;
  c.down_dims = {4, 8};
  c.kernel_size = kernel;
  c.n_groups = 2;
  return c;
}

const DenoiserShape kShape{2, 8, 3, 2};  // D=2, H=8, O=3, To=2

/// Coordinates to check: up to `per_tensor` from every tensor, so every layer is covered.
std::vector<Eigen::Index> EveryTensor(const ParameterLayout& layout, int per_tensor, Rng& rng) {
  std::vector<Eigen::Index> out;
  for (const TensorSpec& t : layout.tensors()) {
    for (Eigen::Index i : SampleIndices(t.size(), per_tensor, rng)) out.push_back(t.offset + i);
  }
  return out;
}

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
    Mat y, dx, dcond = Mat::Zero(cond_dim, batch);
    block.Forward(layout, params, x, len, cond, &y, &cache);
    Vec grad = Vec::Zero(layout.size());
    block.Backward(layout, params, x, len, cond, &cache, r, &grad, &dx, &dcond);
    const auto run = [&](const Vec& p, const Mat& xx, const Mat& cc) {
      typename ConditionalResidualBlock<double>::Cache c;
      Mat out;
      block.Forward(layout, p, xx, len, cc, &out, &c);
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

// ---- the network ----------------------------------------------------------------------

TEST_CASE("U-Net has the documented tensors, parameter count and multiply-adds") {
  UnetDenoiser<float> net(TinyUnet(), kShape, 1);
  std::vector<std::string> names;
  for (const TensorSpec& t : net.layout().tensors()) {
    if (t.name.size() > 7 && t.name.compare(t.name.size() - 7, 7, "/weight") == 0) {
      names.push_back(t.name.substr(0, t.name.size() - 7));
    }
  }
  const auto res = [](const std::string& b, bool residual) {
    std::vector<std::string> v{b + "/conv0", b + "/norm0", b + "/film", b + "/conv1", b + "/norm1"};
    if (residual) v.push_back(b + "/residual");
    return v;
  };
  std::vector<std::string> expected{"time/fc1", "time/fc2"};
  for (const auto& part : {res("down/0/res/0", true), res("down/0/res/1", false),
                           std::vector<std::string>{"down/0/downsample"}, res("down/1/res/0", true),
                           res("down/1/res/1", false), res("mid/0", false), res("mid/1", false),
                           res("up/0/res/0", true), res("up/0/res/1", false),
                           std::vector<std::string>{"up/0/upsample", "final/conv", "final/norm", "final/out"}}) {
    expected.insert(expected.end(), part.begin(), part.end());
  }
  CHECK(names == expected);
  CHECK(2 * names.size() == net.layout().tensors().size());  // each with a bias
  const auto shape_of = [&](const std::string& name) {
    for (const TensorSpec& t : net.layout().tensors()) {
      if (t.name == name) return std::make_pair(t.rows, t.cols);
    }
    return std::make_pair(-1, -1);
  };
  CHECK(shape_of("down/0/res/0/conv0/weight") == std::make_pair(4, 3 * 2));
  CHECK(shape_of("down/0/res/0/film/weight") == std::make_pair(8, 6 + 3 * 2));
  CHECK(shape_of("up/0/res/0/conv0/weight") == std::make_pair(4, 3 * 16));
  CHECK(shape_of("up/0/res/0/residual/weight") == std::make_pair(4, 16));
  CHECK(shape_of("final/out/weight") == std::make_pair(2, 4));
  CHECK(net.layout().size() == UnetParameterCount(TinyUnet(), 2, 6));
  CHECK(UnetParameterCount(TinyUnet(5), 2, 6) == UnetDenoiser<float>(TinyUnet(5), kShape, 1).layout().size());

  // Multiply-adds per sample, counted by hand (k = 3, condition 12 = 6 + 3 * 2):
  // a conv is cout * cin * k per output position, a FiLM projection 12 * 2 * cout.
  const int64_t time = 6 * 24 + 24 * 6;
  const int64_t down0 = (4 * 2 * 3 * 8 + 12 * 8 + 4 * 4 * 3 * 8 + 4 * 2 * 8) +
                        (4 * 4 * 3 * 8 + 12 * 8 + 4 * 4 * 3 * 8) + 4 * 4 * 3 * 4;
  const int64_t down1 = (8 * 4 * 3 * 4 + 12 * 16 + 8 * 8 * 3 * 4 + 8 * 4 * 4) +
                        (8 * 8 * 3 * 4 + 12 * 16 + 8 * 8 * 3 * 4);
  const int64_t mid = 2 * (8 * 8 * 3 * 4 + 12 * 16 + 8 * 8 * 3 * 4);
  const int64_t up0 = (4 * 16 * 3 * 4 + 12 * 8 + 4 * 4 * 3 * 4 + 4 * 16 * 4) +
                      (4 * 4 * 3 * 4 + 12 * 8 + 4 * 4 * 3 * 4) + 4 * 4 * 3 * 8;
  const int64_t fin = 4 * 4 * 3 * 8 + 2 * 4 * 8;
  CHECK(net.MultiplyAddsPerSample() == time + down0 + down1 + mid + up0 + fin);
}

void CheckWholeNetworkGradients(const NetworkConfig& config, const DenoiserShape& shape) {
  Rng rng(17);
  UnetDenoiser<double> net(config, shape, 3);
  // Move GroupNorm's gamma and beta off 1 and 0 so their gradients are tested in general.
  net.mutable_params() += 0.05 * RandomMatrix(net.params().size(), 1, rng);
  const int b = 3;
  const Mat x = RandomMatrix(shape.sample_dim(), b, rng), obs = RandomMatrix(shape.cond_dim(), b, rng);
  const Mat r = RandomMatrix(shape.sample_dim(), b, rng);
  Vec level(b);
  level << 0, 17, 93;
  auto tape = net.NewTape();
  Mat out, dx;
  net.Forward(x, obs, level, &out, tape.get());
  REQUIRE(out.rows() == shape.sample_dim());
  Vec grad = Vec::Zero(net.layout().size());
  net.Backward(tape.get(), r, &grad, &dx);
  UnetDenoiser<double> probe = net;
  const auto loss_p = [&](const Vec& p) {
    probe.mutable_params() = p;
    Mat o;
    probe.Forward(x, obs, level, &o, nullptr);
    return (o.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss_p, net.params(), grad, EveryTensor(net.layout(), 12, rng)) < kTol);
  const auto loss_x = [&](const Vec& v) {
    Mat o;
    net.Forward(Eigen::Map<const Mat>(v.data(), x.rows(), b), obs, level, &o, nullptr);
    return (o.array() * r.array()).sum();
  };
  CHECK(MaxRelativeError(loss_x, Flat(x), Flat(dx), SampleIndices(x.size(), 1000, rng)) < kTol);
  // A second backward through the same tape adds the same gradient again.
  Vec grad2 = grad;
  net.Backward(tape.get(), r, &grad2, nullptr);
  CHECK((grad2 - 2 * grad).cwiseAbs().maxCoeff() < 1e-9 * (1 + grad.cwiseAbs().maxCoeff()));
}

TEST_CASE("U-Net gradients w.r.t. every tensor and the input match finite differences") {
  SECTION("down_dims [4, 8], k 3") { CheckWholeNetworkGradients(TinyUnet(3), kShape); }
  SECTION("down_dims [4, 8], k 5") { CheckWholeNetworkGradients(TinyUnet(5), kShape); }
  SECTION("three levels") {
    NetworkConfig c = TinyUnet(3);
    c.down_dims = {2, 4, 6};
    CheckWholeNetworkGradients(c, kShape);
  }
  SECTION("one level") {
    NetworkConfig c = TinyUnet(3);
    c.down_dims = {4};
    CheckWholeNetworkGradients(c, DenoiserShape{2, 5, 3, 2});
  }
  SECTION("without conditioning") { CheckWholeNetworkGradients(TinyUnet(3), DenoiserShape{5, 8, 0, 2}); }
}

TEST_CASE("U-Net in float agrees with double") {
  Rng rng(21);
  UnetDenoiser<float> f(TinyUnet(5), kShape, 4);
  UnetDenoiser<double> d(TinyUnet(5), kShape, 4);
  CHECK((f.params().cast<double>() - d.params()).cwiseAbs().maxCoeff() < 1e-7);
  d.mutable_params() = f.params().cast<double>();
  const Mat x = RandomMatrix(16, 6, rng), obs = RandomMatrix(6, 6, rng);
  Vec level = Vec::LinSpaced(6, 0, 99);
  Matrix of;
  Mat od;
  f.Forward(x.cast<float>(), obs.cast<float>(), level.cast<float>(), &of, nullptr);
  d.Forward(x, obs, level, &od, nullptr);
  INFO("max |float - double| " << (of.cast<double>() - od).cwiseAbs().maxCoeff());
  CHECK((of.cast<double>() - od).cwiseAbs().maxCoeff() < 1e-4 * (1 + od.cwiseAbs().maxCoeff()));
  // Gradients too.
  auto tf = f.NewTape();
  auto td = d.NewTape();
  f.Forward(x.cast<float>(), obs.cast<float>(), level.cast<float>(), &of, tf.get());
  d.Forward(x, obs, level, &od, td.get());
  const Mat r = RandomMatrix(16, 6, rng);
  Vector gf = Vector::Zero(f.layout().size());
  Vec gd = Vec::Zero(d.layout().size());
  f.Backward(tf.get(), r.cast<float>(), &gf, nullptr);
  d.Backward(td.get(), r, &gd, nullptr);
  CHECK((gf.cast<double>() - gd).cwiseAbs().maxCoeff() < 1e-3 * (1 + gd.cwiseAbs().maxCoeff()));
}

TEST_CASE("A U-Net sample's output is bitwise the same in any batch and run") {
  NetworkConfig c = TinyUnet(5);
  c.down_dims = {16, 32, 64};
  c.n_groups = 8;
  c.time_embed_dim = 16;
  const DenoiserShape shape{2, 16, 5, 2};
  UnetDenoiser<float> net(c, shape, 8);
  Rng rng(22);
  const int n = 17;
  const Matrix x = RandomMatrix(32, n, rng).cast<float>(), obs = RandomMatrix(10, n, rng).cast<float>();
  Vector level(n);
  for (int i = 0; i < n; ++i) level[i] = static_cast<float>((7 * i) % 100);
  std::vector<Matrix> alone(n);
  for (int i = 0; i < n; ++i) net.Forward(x.col(i), obs.col(i), level.segment(i, 1), &alone[static_cast<size_t>(i)], nullptr);
  auto tape = net.NewTape();  // a reused tape must not change anything either
  for (int b = 1; b <= n; ++b) {
    for (const int start : {0, n - b}) {
      CAPTURE(b, start);
      Matrix out;
      net.Forward(x.middleCols(start, b), obs.middleCols(start, b), level.segment(start, b), &out, tape.get());
      bool same = true;
      for (int j = 0; j < b; ++j) same = same && out.col(j) == alone[static_cast<size_t>(start + j)];
      CHECK(same);
    }
  }
  Matrix again;
  net.Forward(x.col(3), obs.col(3), level.segment(3, 1), &again, nullptr);
  CHECK(again == alone[3]);
  const Matrix wrong = Matrix::Zero(31, 2);
  CHECK_THROWS_WITH(net.Forward(wrong, obs.leftCols(2), level.head(2), &again, nullptr),
                    Catch::Contains("expected x (32 x B)"));
}

TEST_CASE("U-Net initialization is seeded and PyTorch-like") {
  UnetDenoiser<float> a(TinyUnet(), kShape, 4), b(TinyUnet(), kShape, 4), c(TinyUnet(), kShape, 5);
  CHECK(a.params() == b.params());
  CHECK(a.params() != c.params());
  for (const TensorSpec& t : a.layout().tensors()) {
    CAPTURE(t.name);
    const auto v = TensorView(a.params(), t);
    if (t.name.find("norm") != std::string::npos) {
      CHECK((t.name.find("/weight") != std::string::npos ? v.isOnes() : v.isZero()));
    } else {
      const int fan_in = t.name.find("/bias") != std::string::npos
                             ? -1 : t.cols;
      if (fan_in > 0) CHECK(v.cwiseAbs().maxCoeff() <= 1.0f / std::sqrt(static_cast<float>(fan_in)));
    }
  }
  const auto made = MakeDenoiser<float>(TinyUnet(), kShape, 4);
  CHECK(made->params() == a.params());
}

// ---- config ---------------------------------------------------------------------------

PolicyConfig UnetPolicy() {
  PolicyConfig p;
  p.horizon = 8;
  p.obs_horizon = 2;
  p.action_horizon = 4;
  p.obs_dim = 3;
  p.action_dim = 2;
  p.network = TinyUnet();
  return p;
}

TEST_CASE("Bad unet1d settings are refused naming the key") {
  PolicyConfig p = UnetPolicy();
  CHECK_NOTHROW(CheckPolicyConfig(p));
  p.network.n_groups = 3;
  CHECK_THROWS_WITH(CheckPolicyConfig(p), Catch::Contains("policy.network.n_groups") && Catch::Contains("down_dims[0] = 4"));
  p = UnetPolicy();
  p.horizon = 6;  // three levels halve twice: 6 is not a multiple of 4
  p.action_horizon = 2;
  p.network.down_dims = {4, 8, 8};
  CHECK_THROWS_WITH(CheckPolicyConfig(p), Catch::Contains("policy.horizon") && Catch::Contains("divisible by 2^(levels - 1) = 4"));
  p.horizon = 8;
  CHECK_NOTHROW(CheckPolicyConfig(p));
  p = UnetPolicy();
  p.network.down_dims.clear();
  CHECK_THROWS_WITH(CheckPolicyConfig(p), Catch::Contains("policy.network.down_dims"));
  p = UnetPolicy();
  p.network.kernel_size = 4;
  CHECK_THROWS_WITH(CheckPolicyConfig(p), Catch::Contains("policy.network.kernel_size") && Catch::Contains("odd"));
  // Building the network directly names the key too.
  NetworkConfig bad = TinyUnet();
  bad.n_groups = 3;
  CHECK_THROWS_WITH(UnetDenoiser<float>(bad, kShape, 0), Catch::Contains("network.n_groups"));
  CHECK_THROWS_WITH(MakeDenoiser<float>(TinyUnet(), DenoiserShape{2, 7, 3, 2}, 0), Catch::Contains("horizon"));
  // From YAML: bounds of the new keys, and they belong to unet1d only.
  CHECK_THROWS_WITH(ParseConfig<PolicyConfig>("network: {type: unet1d, down_dims: [64, 0]}"),
                    Catch::Contains("network.down_dims") && Catch::Contains("value 0 is out of range"));
  CHECK_THROWS_WITH(ParseConfig<PolicyConfig>("network: {type: residual_mlp, down_dims: [64]}"),
                    Catch::Contains("network.down_dims"));
}

TEST_CASE("unet1d keys round-trip through YAML, and residual_mlp configs do not show them") {
  const PolicyConfig parsed = ParseConfig<PolicyConfig>(
      "network: {type: unet1d, down_dims: [32, 64], kernel_size: 3, n_groups: 4, time_embed_dim: 16}");
  CHECK(parsed.network.down_dims == std::vector<int>{32, 64});
  CHECK(parsed.network.kernel_size == 3);
  CHECK(parsed.network.n_groups == 4);
  const std::string yaml = ConfigToYaml(parsed);
  CHECK(yaml.find("down_dims") != std::string::npos);
  const PolicyConfig again = ParseConfig<PolicyConfig>(yaml);
  CHECK(ConfigToYaml(again) == yaml);
  const std::string mlp = ConfigToYaml(PolicyConfig{});
  CHECK(mlp.find("down_dims") == std::string::npos);
  CHECK(mlp.find("kernel_size") == std::string::npos);
  CHECK(mlp.find("n_groups") == std::string::npos);
}

TEST_CASE("Memory estimate of a unet1d policy counts its parameters exactly") {
  PolicyConfig p = UnetPolicy();
  const MemoryEstimate m = EstimateMemory(p);
  CHECK(m.parameters == static_cast<double>(MakeDenoiser<float>(p.network, ShapeOf(p), 0)->layout().size()));
  CHECK(EstimateMemory(p, 256).bytes > m.bytes);
}

// ---- training, checkpoints, sampling --------------------------------------------------

fs::path TempPath(const std::string& name) { return testing::TestTempPath("sgad_unet_test", name); }

TrainingRunConfig SmallUnetRun() {
  TrainingRunConfig c;
  c.policy.horizon = 8;
  c.policy.obs_horizon = 2;
  c.policy.action_horizon = 4;
  c.policy.obs_keys = {"pos", "phase"};
  c.policy.network.type = "unet1d";
  c.policy.network.down_dims = {16, 32};
  c.policy.network.kernel_size = 3;
  c.policy.network.n_groups = 4;
  c.policy.network.time_embed_dim = 16;
  c.policy.scheduler.type = "ddpm";
  c.train.batch_size = 32;
  c.train.num_steps = 300;
  c.train.warmup_steps = 20;
  c.train.optimizer.lr = 1e-3;
  c.train.val_ratio = 0.2;
  c.train.val_every = 150;
  c.train.val_batches = 2;
  c.train.checkpoint_every = 0;
  c.train.seed = 5;
  return c;
}

TEST_CASE("A small U-Net trains: the loss falls and the model samples near the demonstrations") {
  const std::string demos = testing::WriteCircleDemos(TempPath("circle.hdf5").string(), 10, 40);
  const EpisodeDataset data = LoadRobomimicEpisodes(demos, {"pos", "phase"});
  Trainer trainer(SmallUnetRun(), data);
  const double before = trainer.ValidationLoss();
  double first = 0, last = 0, val = 0;
  const fs::path out = TempPath("unet_model.h5");
  trainer.Run(out.string(), [&](const TrainProgress& p) {
    if (p.step <= 10) first += p.loss / 10;
    if (p.step > 290) last += p.loss / 10;
    if (p.val_loss) val = *p.val_loss;
  });
  INFO("val " << before << " -> " << val << "; train (mean of 10 steps) " << first << " -> " << last);
  CHECK(val < 0.3 * before);
  CHECK(last < 0.3 * first);

  // The checkpoint loads into a unet1d policy whose samples lie near the demonstrations.
  const Policy policy = Policy::Load(out.string());
  CHECK(policy.config().network.type == "unet1d");
  Eigen::MatrixXd hist(3, 2);
  hist << 356, 356 - 1.1, 256, 256 + 15, 1, 1;
  const auto chunks = policy.Sample({hist}, {1});
  REQUIRE(chunks[0].rows() == 2);
  REQUIRE(chunks[0].cols() == 8);
  CHECK(chunks[0].allFinite());
  CHECK(chunks[0].minCoeff() > 100);
  CHECK(chunks[0].maxCoeff() < 412);
}

Checkpoint UnetCheckpoint() {
  Checkpoint c;
  c.config.policy = UnetPolicy();
  c.config.policy.obs_keys = {"agent_pos", "block"};
  c.config.policy.scheduler.type = "ddim";
  auto net = MakeDenoiser<float>(c.config.policy.network, ShapeOf(c.config.policy), 1);
  c.params = net->params();
  c.ema = 0.5f * net->params();
  c.obs_normalizer = Normalizer(Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 10, 3));
  c.action_normalizer = Normalizer(Eigen::Vector2d(0, 0), Eigen::Vector2d(512, 512));
  return c;
}

TEST_CASE("A U-Net checkpoint round-trips to bitwise-equal outputs, a wrong config is named") {
  const Checkpoint c = UnetCheckpoint();
  const fs::path path = TempPath("unet_roundtrip.h5");
  SaveCheckpoint(path.string(), c);
  const Checkpoint r = LoadCheckpoint(path.string());
  CHECK(ConfigToYaml(r.config) == ConfigToYaml(c.config));
  CHECK(r.params == c.params);
  CHECK(r.ema == c.ema);
  {
    hdf5::File f = hdf5::File::Open(path.string());
    CHECK(f.Root().IsDataset("params/down/0/res/0/conv0/weight"));
    CHECK(f.Root().IsDataset("ema/final/out/bias"));
  }
  const PolicyConfig& pc = c.config.policy;
  auto net = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  net->mutable_params() = c.ema;
  const Policy original(pc, c.obs_normalizer, c.action_normalizer, std::move(net));
  const Policy loaded = Policy::Load(path.string());
  Eigen::MatrixXd h(3, 2);
  h << 0.5, -0.5, 3, 4, 2.5, 2.5;
  CHECK(original.Sample({h, 0.5 * h}, {4, 5}) == loaded.Sample({h, 0.5 * h}, {4, 5}));

  // The same file with a config whose network differs: the mismatching tensor is named.
  const fs::path wrong = TempPath("unet_wrong_config.h5");
  fs::copy_file(path, wrong, fs::copy_options::overwrite_existing);
  {
    hdf5::File f = hdf5::File::Open(wrong.string(), /*writable=*/true);
    std::string yaml = f.Root().ReadStringAttribute("config");
    const auto at = yaml.find("kernel_size: 3");
    REQUIRE(at != std::string::npos);
    yaml.replace(at, 14, "kernel_size: 5");
    f.Root().SetStringAttribute("config", yaml);
  }
  CHECK_THROWS_WITH(LoadCheckpoint(wrong.string()),
                    Catch::Contains("down/0/res/0/conv0/weight") && Catch::Contains("expected (4, 10)"));
  // And one whose config is invalid for a unet (n_groups not dividing) names the key.
  {
    hdf5::File f = hdf5::File::Open(wrong.string(), /*writable=*/true);
    std::string yaml = f.Root().ReadStringAttribute("config");
    const auto at = yaml.find("n_groups: 2");
    REQUIRE(at != std::string::npos);
    yaml.replace(at, 11, "n_groups: 3");
    f.Root().SetStringAttribute("config", yaml);
  }
  CHECK_THROWS_WITH(LoadCheckpoint(wrong.string()), Catch::Contains("n_groups") && Catch::Contains(wrong.string()));
}

TEST_CASE("The documented h5py + numpy unet script reproduces the network's forward pass") {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") != 0) {
    WARN("python3 with h5py and numpy is not installed; skipping");
    return;
  }
  Checkpoint c = UnetCheckpoint();
  c.config.policy.network.down_dims = {4, 8, 8};  // three levels: two skips used
  c.config.policy.network.kernel_size = 5;
  auto made = MakeDenoiser<float>(c.config.policy.network, ShapeOf(c.config.policy), 2);
  Rng prng(30);
  // Perturb everything, GroupNorm's gamma and beta included.
  c.ema = made->params() + (0.2 * RandomMatrix(made->params().size(), 1, prng)).cast<float>();
  c.params = c.ema;
  const fs::path path = TempPath("unet_forward.h5");
  SaveCheckpoint(path.string(), c);
  const PolicyConfig& pc = c.config.policy;
  const DenoiserShape shape = ShapeOf(pc);
  Rng rng(8);
  const Mat x = RandomMatrix(shape.sample_dim(), 3, rng), obs = RandomMatrix(shape.cond_dim(), 3, rng);
  Vec level(3);
  level << 0, 12, 99;
  const fs::path inputs = TempPath("unet_forward_inputs.h5");
  {
    const hid_t f = H5Fcreate(inputs.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const auto write = [f](const char* name, const Mat& m) {
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
      const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
      const hid_t space = H5Screate_simple(2, dims, nullptr);
      const hid_t ds = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rm.data());
      H5Dclose(ds);
      H5Sclose(space);
    };
    write("x", x);
    write("obs", obs);
    write("level", level.transpose());
    H5Fclose(f);
  }
  const std::string cmd = "/usr/bin/python3 " SGAD_SOURCE_DIR "/docs/checkpoint_forward_unet.py " +
                          path.string() + " " + inputs.string();
  std::FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  std::vector<double> values;
  double v;
  while (std::fscanf(pipe, "%lf", &v) == 1) values.push_back(v);
  REQUIRE(pclose(pipe) == 0);
  auto net = MakeDenoiser<float>(pc.network, shape, 0);
  net->mutable_params() = c.ema;
  Matrix out;
  net->Forward(x.cast<float>(), obs.cast<float>(), level.cast<float>(), &out, nullptr);
  REQUIRE(values.size() == static_cast<size_t>(out.size()));
  double worst = 0;
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    for (Eigen::Index b = 0; b < out.cols(); ++b) {
      worst = std::max(worst, std::abs(values[static_cast<size_t>(r * out.cols() + b)] - out(r, b)));
    }
  }
  INFO("max |numpy - C++| " << worst << " of outputs up to " << out.cwiseAbs().maxCoeff());
  CHECK(worst < 1e-4 * (1 + out.cwiseAbs().maxCoeff()));
}

TEST_CASE("A U-Net policy samples bitwise-equal chunks with one and two threads in any batch") {
  PolicyConfig pc = UnetPolicy();
  pc.horizon = 16;
  pc.action_horizon = 8;
  pc.network.down_dims = {16, 32, 64};
  pc.network.n_groups = 8;
  pc.network.kernel_size = 5;
  pc.network.time_embed_dim = 16;
  pc.scheduler.type = "ddim";
  pc.scheduler.diffusion.ddim_steps = 4;
  Normalizer obs(Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 10, 6));
  Normalizer act(Eigen::Vector2d(0, 100), Eigen::Vector2d(512, 200));
  const Policy policy(pc, obs, act, MakeDenoiser<float>(pc.network, ShapeOf(pc), 3));
  std::vector<Eigen::MatrixXd> histories;
  for (int i = 0; i < 33; ++i) {
    Eigen::MatrixXd h(3, 2);
    h << 0.1 * i - 0.5, -0.2, 1.0 + 0.2 * i, 2.0, 5.5, 5.5;
    histories.push_back(h);
  }
  const int before = omp_get_max_threads();
  const auto alone = policy.Sample({histories[0]}, {77});
  for (const size_t batch : {2u, 9u, 17u, 33u}) {
    std::vector<Eigen::MatrixXd> o(histories.begin(), histories.begin() + static_cast<long>(batch));
    std::vector<uint64_t> seeds(batch);
    for (size_t i = 0; i < batch; ++i) seeds[i] = 1000 + i;
    const size_t at = batch / 2;
    o[at] = histories[0];
    seeds[at] = 77;
    omp_set_num_threads(1);
    const auto one = policy.Sample(o, seeds);
    omp_set_num_threads(2);
    const auto two = policy.Sample(o, seeds);
    omp_set_num_threads(before);
    CAPTURE(batch);
    CHECK(one[at] == alone[0]);
    bool same = true;
    for (size_t i = 0; i < batch; ++i) same = same && one[i] == two[i];
    CHECK(same);
  }
}

}  // namespace
}  // namespace sgad
