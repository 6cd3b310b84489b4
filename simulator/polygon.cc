#include "simulator/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sgad {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Positive when p lies left of the directed edge a->b (inside for a CCW polygon).
double Side(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return Cross(b - a, p - a);
}

}  // namespace

Eigen::Vector2d Pose2::Apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

ConvexPolygon Rectangle(double x0, double y0, double x1, double y1) {
  if (!(x0 < x1 && y0 < y1)) throw std::invalid_argument("Rectangle: need x0 < x1 and y0 < y1");
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

ConvexPolygon Transform(const ConvexPolygon& polygon, const Pose2& pose) {
  ConvexPolygon out;
  out.reserve(polygon.size());
  for (const Eigen::Vector2d& p : polygon) out.push_back(pose.Apply(p));
  return out;
}

double SignedArea(const ConvexPolygon& polygon) {
  double twice = 0.0;
  for (size_t i = 0, n = polygon.size(); i < n; ++i) {
    twice += Cross(polygon[i], polygon[(i + 1) % n]);
  }
  return 0.5 * twice;
}

ConvexPolygon ClipConvex(const ConvexPolygon& subject, const ConvexPolygon& clip) {
  ConvexPolygon output = subject;
  for (size_t e = 0, m = clip.size(); e < m && !output.empty(); ++e) {
    const Eigen::Vector2d& a = clip[e];
    const Eigen::Vector2d& b = clip[(e + 1) % m];
    ConvexPolygon input;
    input.swap(output);
    for (size_t i = 0, n = input.size(); i < n; ++i) {
      const Eigen::Vector2d& p = input[i];
      const Eigen::Vector2d& q = input[(i + 1) % n];
      const double sp = Side(a, b, p);
      const double sq = Side(a, b, q);
      if (sp >= 0.0) output.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) {
        output.push_back(p + (q - p) * (sp / (sp - sq)));
      }
    }
  }
  if (output.size() < 3) output.clear();
  return output;
}

double IntersectionArea(const std::vector<ConvexPolygon>& a, const std::vector<ConvexPolygon>& b) {
  double area = 0.0;
  for (const ConvexPolygon& pa : a) {
    for (const ConvexPolygon& pb : b) area += std::max(0.0, SignedArea(ClipConvex(pa, pb)));
  }
  return area;
}

double DistanceToConvex(const Eigen::Vector2d& p, const ConvexPolygon& polygon) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    if (Side(a, b, p) < 0.0) inside = false;
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return inside ? 0.0 : best;
}

}  // namespace sgad
