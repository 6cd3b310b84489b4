// Observation inpainting of trajectories that predict observations with actions.

#include "model/inpainting.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

TEST_CASE("Inpainting writes the observed steps and nothing else") {
  const int a = 2, o = 3, to = 2, h = 4, d = a + o;
  Matrix obs(o * to, 2);
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = 100.0f + static_cast<float>(i);
  const ObservationInpainting inpainting(a, o, to, obs);
  Matrix traj = Matrix::Constant(d * h, 2, -7.0f);
  inpainting.Apply(&traj);
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < h; ++k) {
      for (int r = 0; r < d; ++r) {
        const float got = traj(k * d + r, b);
        if (k < to && r >= a) {
          CHECK(got == obs(k * o + (r - a), b));
        } else {
          CHECK(got == -7.0f);
        }
      }
    }
  }
  const Vector mask = inpainting.PredictedRows(h);
  REQUIRE(mask.size() == d * h);
  CHECK(mask.sum() == Approx(d * h - o * to));
  CHECK(mask(a) == 0.0f);              // step 0, first observation row
  CHECK(mask(d + a + o - 1) == 0.0f);  // step 1, last observation row
  CHECK(mask(2 * d + a) == 1.0f);      // step 2 is predicted
  CHECK(mask(0) == 1.0f);              // actions are always predicted

  // A block of columns takes the matching observations.
  Matrix second = Matrix::Zero(d * h, 1);
  inpainting.Apply(Eigen::Ref<Matrix>(second), 1);
  CHECK(second(a, 0) == obs(0, 1));
}

TEST_CASE("Inpainting rejects shapes that do not match") {
  Matrix obs = Matrix::Zero(6, 2);
  CHECK_THROWS_WITH(ObservationInpainting(2, 3, 3, obs), Catch::Contains("expected O*To = 9"));
  const ObservationInpainting inpainting(2, 3, 2, obs);
  Matrix wrong_rows = Matrix::Zero(11, 2);
  CHECK_THROWS_AS(inpainting.Apply(&wrong_rows), std::invalid_argument);
  Matrix too_many_columns = Matrix::Zero(20, 3);
  CHECK_THROWS_AS(inpainting.Apply(&too_many_columns), std::invalid_argument);
}

}  // namespace
}  // namespace sgad
