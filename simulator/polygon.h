#pragma once

// Exact 2-D convex polygon geometry: rigid transforms, areas and intersections.
// Used for PushT coverage (the T is the union of two rectangles).

#include <vector>

#include <Eigen/Core>

namespace sgad {

/// A convex polygon as its vertices in counter-clockwise order (any length unit).
using ConvexPolygon = std::vector<Eigen::Vector2d>;

/// A planar rigid pose: translation (x, y) and rotation theta (rad, counter-clockwise).
struct Pose2 {
  double x = 0.0;      ///< translation x
  double y = 0.0;      ///< translation y
  double theta = 0.0;  ///< rotation in radians
  /// Maps a point from the local frame to the world frame.
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const;
};

/// The axis-aligned rectangle [x0, x1] x [y0, y1] as a counter-clockwise polygon.
/// Throws std::invalid_argument unless x0 < x1 and y0 < y1. Thread-safe.
ConvexPolygon Rectangle(double x0, double y0, double x1, double y1);

/// `polygon` moved by `pose`. Thread-safe.
ConvexPolygon Transform(const ConvexPolygon& polygon, const Pose2& pose);

/// Signed area (positive for counter-clockwise), by the shoelace formula. Thread-safe.
double SignedArea(const ConvexPolygon& polygon);

/// Intersection of two convex counter-clockwise polygons (Sutherland-Hodgman clipping of
/// `subject` by each edge of `clip`); empty when they do not overlap. Thread-safe.
ConvexPolygon ClipConvex(const ConvexPolygon& subject, const ConvexPolygon& clip);

/// Area of the intersection of two unions of convex pieces. Exact when the pieces of
/// each union have pairwise disjoint interiors (they may share edges). Thread-safe.
double IntersectionArea(const std::vector<ConvexPolygon>& a, const std::vector<ConvexPolygon>& b);

/// Shortest distance from `p` to the boundary-or-interior of a convex CCW polygon
/// (0 inside). Thread-safe.
double DistanceToConvex(const Eigen::Vector2d& p, const ConvexPolygon& polygon);

}  // namespace sgad
