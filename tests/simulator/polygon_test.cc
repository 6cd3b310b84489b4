#include "simulator/polygon.h"

#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

TEST_CASE("Rectangle and SignedArea", "[polygon]") {
  CHECK(SignedArea(Rectangle(0, 0, 3, 2)) == Approx(6.0));
  ConvexPolygon cw = Rectangle(0, 0, 3, 2);
  std::reverse(cw.begin(), cw.end());
  CHECK(SignedArea(cw) == Approx(-6.0));
  CHECK_THROWS(Rectangle(1, 0, 0, 1));
}

TEST_CASE("Transform is a rigid motion", "[polygon]") {
  const Pose2 pose{10.0, -5.0, 0.7};
  const ConvexPolygon moved = Transform(Rectangle(-1, -2, 3, 4), pose);
  CHECK(SignedArea(moved) == Approx(24.0));
  const Eigen::Vector2d p = pose.Apply({1.0, 0.0});
  CHECK(p.x() == Approx(10.0 + std::cos(0.7)));
  CHECK(p.y() == Approx(-5.0 + std::sin(0.7)));
}

TEST_CASE("ClipConvex computes exact intersections", "[polygon]") {
  const ConvexPolygon a = Rectangle(0, 0, 2, 2);
  SECTION("partial overlap") {
    CHECK(SignedArea(ClipConvex(a, Rectangle(1, 1, 3, 3))) == Approx(1.0));
  }
  SECTION("containment") {
    CHECK(SignedArea(ClipConvex(a, Rectangle(0.5, 0.5, 1.0, 1.5))) == Approx(0.5));
    CHECK(SignedArea(ClipConvex(Rectangle(0.5, 0.5, 1.0, 1.5), a)) == Approx(0.5));
  }
  SECTION("disjoint and edge-sharing give nothing") {
    CHECK(ClipConvex(a, Rectangle(5, 5, 6, 6)).empty());
    CHECK(IntersectionArea({a}, {Rectangle(2, 0, 4, 2)}) == Approx(0.0).margin(1e-12));
  }
  SECTION("a square rotated by 45 degrees inside its circumscribed square") {
    // The unit-diagonal diamond centred at (1, 1) with vertices on the square's edges.
    const ConvexPolygon diamond = {{1, 0}, {2, 1}, {1, 2}, {0, 1}};
    CHECK(SignedArea(ClipConvex(a, diamond)) == Approx(2.0));
    // Shifted right by 1: only its left half, the triangle (1,1) (2,0) (2,2), overlaps.
    const ConvexPolygon shifted = {{2, 0}, {3, 1}, {2, 2}, {1, 1}};
    CHECK(SignedArea(ClipConvex(a, shifted)) == Approx(1.0));
  }
}

TEST_CASE("IntersectionArea sums over convex pieces", "[polygon]") {
  // An L of two unit squares against a 2x2 square covering one and a half of them.
  const std::vector<ConvexPolygon> l = {Rectangle(0, 0, 1, 1), Rectangle(1, 0, 2, 1)};
  CHECK(IntersectionArea(l, {Rectangle(0.5, -1, 3, 3)}) == Approx(1.5));
}

TEST_CASE("DistanceToConvex", "[polygon]") {
  const ConvexPolygon a = Rectangle(0, 0, 2, 2);
  CHECK(DistanceToConvex({1, 1}, a) == 0.0);
  CHECK(DistanceToConvex({5, 1}, a) == Approx(3.0));
  CHECK(DistanceToConvex({5, 6}, a) == Approx(5.0));
}

}  // namespace
}  // namespace sgad
