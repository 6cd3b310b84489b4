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
