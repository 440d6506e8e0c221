#include "core/ground_footprint.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace locus::core {
namespace {

constexpr int kAxes = 8;  // 16 half-planes: each axis in both directions
constexpr double kPi = 3.14159265358979323846;
// Pushes each half-plane out by this much so that rounding in the vertex
// computation never leaves a point outside.
constexpr double kOutwardSlackM = 1e-6;

struct Axes {
  std::array<double, kAxes> cos;
  std::array<double, kAxes> sin;
};

const Axes& FootprintAxes() {
  static const Axes axes = [] {
    Axes a;
    for (int k = 0; k < kAxes; ++k) {
      a.cos[k] = std::cos(k * kPi / kAxes);
      a.sin[k] = std::sin(k * kPi / kAxes);
    }
    return a;
  }();
  return axes;
}

// Support values of a point set along the kAxes axes, both ways.
struct Support {
  std::array<double, kAxes> max;
  std::array<double, kAxes> min;
  Support() {
    max.fill(-std::numeric_limits<double>::infinity());
    min.fill(std::numeric_limits<double>::infinity());
  }
  void Add(double x, double y, const Axes& axes) {
    for (int k = 0; k < kAxes; ++k) {
      const double s = axes.cos[k] * x + axes.sin[k] * y;
      max[k] = std::max(max[k], s);
      min[k] = std::min(min[k], s);
    }
  }
};

GroundFootprint FootprintFromSupport(const Support& support) {
  GroundFootprint out;
  if (!(support.min[0] <= support.max[0])) return out;
  // Half-plane i (angle i * pi / kAxes, i in [0, 2 kAxes)): d_i . p <= h_i.
  constexpr int kPlanes = 2 * kAxes;
  std::array<double, kPlanes> h, c, s;
  const Axes& axes = FootprintAxes();
  for (int i = 0; i < kPlanes; ++i) {
    const int k = i % kAxes;
    const double sign = i < kAxes ? 1.0 : -1.0;
    c[i] = sign * axes.cos[k];
    s[i] = sign * axes.sin[k];
    h[i] = (i < kAxes ? support.max[k] : -support.min[k]) + kOutwardSlackM;
  }
  // Every line touches the points, so each contributes an edge (maybe of
  // zero length) in angular order: the vertices are where consecutive
  // lines meet, counter-clockwise.
  const double det = std::sin(kPi / kAxes);
  std::vector<Eigen::Vector2d>& vertices = out.polygon_world.vertices_m;
  for (int i = 0; i < kPlanes; ++i) {
    const int j = (i + 1) % kPlanes;
    const Eigen::Vector2d p((h[i] * s[j] - h[j] * s[i]) / det, (c[i] * h[j] - c[j] * h[i]) / det);
    if (!vertices.empty() && (vertices.back() - p).norm() < 1e-9) continue;
    vertices.push_back(p);
  }
  while (vertices.size() > 1 && (vertices.back() - vertices.front()).norm() < 1e-9) {
    vertices.pop_back();
  }
  out.min_xy_m = vertices.front();
  out.max_xy_m = vertices.front();
  for (const Eigen::Vector2d& v : vertices) {
    out.min_xy_m = out.min_xy_m.cwiseMin(v);
    out.max_xy_m = out.max_xy_m.cwiseMax(v);
  }
  return out;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Inside (or on) a counter-clockwise convex polygon of at least 3 vertices.
bool InsideConvex(const Polygon2& convex, const Eigen::Vector2d& p) {
  const auto& v = convex.vertices_m;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (Cross(v[i], v[(i + 1) % v.size()], p) < 0.0) return false;
  }
  return true;
}

}  // namespace

GroundFootprint ComputeGroundFootprint(const PreprocessedFrame& frame) {
  const ScannerModel& scanner = frame.frame.scanner;
  const Axes& axes = FootprintAxes();
  Support support;
  if (frame.valid_pixels == 0) return {};
  const Eigen::Vector3d origin = frame.frame.sensor_in_world.translation();
  support.Add(origin.x(), origin.y(), axes);
  // Only the world x-y of each point is needed: x_w = R.row(0) . p_s + t_x.
  const Eigen::Matrix3d rotation = frame.frame.sensor_in_world.linear();
  const ScannerRays rays = scanner.Rays();
  for (int r = 0; r < frame.range_m.rows; ++r) {
    const float* row = frame.range_m[r];
    for (int c = 0; c < frame.range_m.cols; ++c) {
      const double range = row[c];
      if (std::isnan(range)) continue;
      const Eigen::Vector3d p_sensor = rays.PointAt(r, c, range);
      support.Add(rotation.row(0).dot(p_sensor) + origin.x(),
                  rotation.row(1).dot(p_sensor) + origin.y(), axes);
    }
  }
  return FootprintFromSupport(support);
}

GroundFootprint FootprintOfPoints(const std::vector<Eigen::Vector2d>& points_xy_m) {
  const Axes& axes = FootprintAxes();
  Support support;
  for (const Eigen::Vector2d& p : points_xy_m) support.Add(p.x(), p.y(), axes);
  return FootprintFromSupport(support);
}

bool FootprintMeetsPolygon(const GroundFootprint& footprint, const Polygon2& polygon) {
  if (footprint.empty() || polygon.vertices_m.empty()) return false;
  const auto [lo, hi] = PolygonBounds(polygon);
  if ((lo.array() > footprint.max_xy_m.array()).any() ||
      (hi.array() < footprint.min_xy_m.array()).any()) {
    return false;
  }
  const auto& f = footprint.polygon_world.vertices_m;
  const auto& p = polygon.vertices_m;
  if (polygon.vertices_m.size() >= 3 && PolygonContainsPoint(polygon, f.front())) return true;
  if (f.size() >= 3 && InsideConvex(footprint.polygon_world, p.front())) return true;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector2d& a = f[i];
    const Eigen::Vector2d& b = f[(i + 1) % f.size()];
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (SegmentsMeet(a, b, p[j], p[(j + 1) % p.size()])) return true;
    }
  }
  return false;
}

Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return Polygon2{points};
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& p : points) {  // lower chain
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return Polygon2{hull};
}

}  // namespace locus::core
