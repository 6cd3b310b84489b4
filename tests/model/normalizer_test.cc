#include "model/normalizer.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

TEST_CASE("Normalizer maps each dim's [min, max] to [-1, 1] and back") {
  Eigen::MatrixXd data(3, 4);
  data << 0, 10, 5, 2,     // range 10
      -3, -1, -2, -3,      // range 2
      7, 7, 7, 7;          // constant
  const Normalizer n = Normalizer::Fit(data);
  const Eigen::MatrixXd y = n.Normalize(data);
  CHECK(y.row(0).minCoeff() == Approx(-1));
  CHECK(y.row(0).maxCoeff() == Approx(1));
  CHECK(y(0, 2) == Approx(0));
  CHECK(y(1, 0) == Approx(-1));
  CHECK(y(1, 1) == Approx(1));
  // A constant dim maps to 0 with unit scale, never dividing by ~0.
  CHECK(y.row(2).cwiseAbs().maxCoeff() == Approx(0).margin(1e-12));
  CHECK(n.scale()[2] == 1.0);
  CHECK((n.Unnormalize(y) - data).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::MatrixXd off(3, 1);
  off << 20, 1, 8;
  CHECK(n.Normalize(off)(0, 0) == Approx(3));  // no clipping outside the fitted range
  CHECK(n.Normalize(off)(2, 0) == Approx(1));
}

TEST_CASE("Normalizer::Fit widens a narrow dimension to min_range about its midpoint") {
  Eigen::MatrixXd data(3, 3);
  data << 0, 10, 5,            // range 10: wide enough, kept
      0.2, 0.2005, 0.2002,     // range 5e-4: widened to 0.1
      7, 7, 7;                 // constant: stays constant
  const Normalizer n = Normalizer::Fit(data, 0.1);
  CHECK(n.min()[0] == 0.0);
  CHECK(n.max()[0] == 10.0);
  CHECK(n.min()[1] == Approx(0.20025 - 0.05));
  CHECK(n.max()[1] == Approx(0.20025 + 0.05));
  CHECK(n.scale()[1] == Approx(20.0));  // 2 / 0.1, not 2 / 5e-4 = 4000
  CHECK(n.scale()[2] == 1.0);
  // A value 0.1 past the largest training value maps to about 2 ...
  Eigen::MatrixXd off(3, 1);
  off << 5, 0.3005, 7;
  CHECK(n.Normalize(off)(1, 0) == Approx(2.005).epsilon(1e-9));
  // ... where the fitted limits put it at about 400.
  CHECK(Normalizer::Fit(data).Normalize(off)(1, 0) == Approx(401.0).epsilon(1e-6));
  // 0 keeps the fitted limits bit for bit.
  const Normalizer plain = Normalizer::Fit(data), zero = Normalizer::Fit(data, 0.0);
  CHECK(plain.scale() == zero.scale());
  CHECK(plain.offset() == zero.offset());
  CHECK_THROWS_AS(Normalizer::Fit(data, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(Normalizer::Fit(data, std::nan("")), std::invalid_argument);
}

TEST_CASE("Normalizer rejects bad input") {
  CHECK_THROWS_AS(Normalizer::Fit(Eigen::MatrixXd(2, 0)), std::invalid_argument);
  Eigen::MatrixXd nan(1, 2);
  nan << 1, std::nan("");
  CHECK_THROWS_AS(Normalizer::Fit(nan), std::invalid_argument);
  CHECK_THROWS_AS(Normalizer(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2)), std::invalid_argument);
  const Normalizer n(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2));
  CHECK_THROWS_AS(n.Normalize(Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace sgad
