#include "training/adamw.h"

#include <cmath>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

TEST_CASE("AdamW follows PyTorch's update with decoupled weight decay") {
  OptimizerConfig c;
  c.lr = 0.1;
  c.beta1 = 0.9;
  c.beta2 = 0.99;
  c.eps = 1e-8;
  c.weight_decay = 0.5;
  AdamW opt(c, 2);
  Vector p(2), g(2);
  p << 1.0f, -2.0f;
  g << 0.5f, 0.0f;
  // Reference computed by hand in double.
  double p0 = 1.0, m = 0, v = 0;
  for (int step = 1; step <= 3; ++step) {
    const double gr = 0.5 * step;
    g[0] = static_cast<float>(gr);
    opt.Step(&p, g, 0.1);
    p0 *= 1 - 0.1 * 0.5;
    m = 0.9 * m + 0.1 * gr;
    v = 0.99 * v + 0.01 * gr * gr;
    const double mh = m / (1 - std::pow(0.9, step)), vh = v / (1 - std::pow(0.99, step));
    p0 -= 0.1 * mh / (std::sqrt(vh) + 1e-8);
    CHECK(p[0] == Approx(p0).epsilon(1e-5));
  }
  // Zero gradient: only the decay acts.
  CHECK(p[1] == Approx(-2.0 * std::pow(1 - 0.05, 3)).epsilon(1e-6));
  CHECK(opt.step() == 3);
  CHECK_THROWS_AS(opt.Step(&p, Vector::Zero(3), 0.1), std::invalid_argument);
}

TEST_CASE("Cosine schedule warms up linearly then decays to zero") {
  CHECK(CosineWarmupLr(1e-4, 0, 500, 10500) == 0.0);
  CHECK(CosineWarmupLr(1e-4, 250, 500, 10500) == Approx(0.5e-4));
  CHECK(CosineWarmupLr(1e-4, 500, 500, 10500) == Approx(1e-4));
  CHECK(CosineWarmupLr(1e-4, 5500, 500, 10500) == Approx(0.5e-4));
  CHECK(CosineWarmupLr(1e-4, 10500, 500, 10500) == Approx(0).margin(1e-18));
  CHECK(CosineWarmupLr(1e-4, 3, 0, 10) == Approx(1e-4 * 0.5 * (1 + std::cos(M_PI * 0.3))));
}

}  // namespace
}  // namespace sgad
