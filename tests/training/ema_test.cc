#include "training/ema.h"

#include <cmath>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

TEST_CASE("EMA decay follows Diffusion Policy's EMAModel schedule") {
  const EmaConfig c;  // power 0.75, max 0.9999
  Ema ema(c, Vector::Zero(1));
  CHECK(ema.Decay(0) == 0.0);
  CHECK(ema.Decay(1) == 0.0);
  CHECK(ema.Decay(2) == Approx(1 - std::pow(2.0, -0.75)));
  CHECK(ema.Decay(101) == Approx(1 - std::pow(101.0, -0.75)));
  CHECK(ema.Decay(1000000000) == 0.9999);
}

TEST_CASE("EMA copies at first and then averages") {
  Ema ema(EmaConfig{}, Vector::Zero(2));
  Vector p = Vector::Constant(2, 4.0f);
  ema.Update(p, 0);
  CHECK(ema.values()[0] == 4.0f);
  p.setConstant(0.0f);
  ema.Update(p, 1);
  CHECK(ema.values()[0] == 0.0f);
  p.setConstant(1.0f);
  ema.Update(p, 2);
  const double d = 1 - std::pow(2.0, -0.75);
  CHECK(ema.values()[1] == Approx(1 - d));
  CHECK_THROWS_AS(ema.Update(Vector::Zero(3), 3), std::invalid_argument);
}

}  // namespace
}  // namespace sgad
