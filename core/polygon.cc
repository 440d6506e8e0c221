#include "core/polygon.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"

namespace locus::core {
namespace {

double SignedArea(const Polygon2& polygon) {
  const auto& v = polygon.vertices_m;
  double twice_area = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % v.size()];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice_area;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// p, collinear with ab, lies within its bounding box.
bool WithinSegmentBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                      const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

}  // namespace

bool SegmentsMeet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                  const Eigen::Vector2d& d) {
  const double d1 = Cross(c, d, a), d2 = Cross(c, d, b), d3 = Cross(a, b, c), d4 = Cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return (d1 == 0 && WithinSegmentBox(c, d, a)) || (d2 == 0 && WithinSegmentBox(c, d, b)) ||
         (d3 == 0 && WithinSegmentBox(a, b, c)) || (d4 == 0 && WithinSegmentBox(a, b, d));
}

bool PolygonContainsPoint(const Polygon2& polygon, const Eigen::Vector2d& point) {
  bool inside = false;
  const auto& v = polygon.vertices_m;
  if (v.empty()) return false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > point.y()) != (v[j].y() > point.y()) &&
        point.x() <
            (v[j].x() - v[i].x()) * (point.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x()) {
      inside = !inside;
    }
  }
  return inside;
}

bool SegmentMeetsPolygon(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Polygon2& polygon) {
  if (PolygonContainsPoint(polygon, a)) return true;
  const auto& v = polygon.vertices_m;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (SegmentsMeet(a, b, v[i], v[(i + 1) % v.size()])) return true;
  }
  return false;
}

absl::Status ValidatePolygon(const Polygon2& polygon, absl::string_view field) {
  const std::size_t count = polygon.vertices_m.size();
  if (count < 3 || count > kMaxPolygonVertices) {
    return FieldError(
        field, absl::StrCat("a polygon has 3 to ", kMaxPolygonVertices, " vertices, got ", count));
  }
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector2d& v = polygon.vertices_m[i];
    if (!(v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxCoordinateM)) {
      return FieldError(
          absl::StrCat(field, "[", i, "]"),
          absl::StrCat("vertex (", v.x(), ", ", v.y(), ") must be finite and within +-",
                       kMaxCoordinateM, " m on each axis"));
    }
  }
  if (std::abs(SignedArea(polygon)) < 1e-12) return FieldError(field, "polygon encloses no area");
  return absl::OkStatus();
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> PolygonBounds(const Polygon2& polygon) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& v : polygon.vertices_m) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

std::vector<uint8_t> RasterizePolygon(const Polygon2& polygon, const GridGeometry& grid) {
  std::vector<uint8_t> inside(grid.size(), 0);
  const auto& v = polygon.vertices_m;
  std::vector<double> crossings;
  for (int row = 0; row < grid.rows; ++row) {
    const double y = grid.origin_m.y() + (row + 0.5) * grid.resolution_m;
    crossings.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d& a = v[i];
      const Eigen::Vector2d& b = v[(i + 1) % v.size()];
      // Half-open in y so a vertex on the scan line is counted once.
      if ((a.y() <= y) != (b.y() <= y)) {
        crossings.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t k = 0; k + 1 < crossings.size(); k += 2) {
      // Cells whose centre x lies in [x0, x1).
      const double c0 = std::ceil((crossings[k] - grid.origin_m.x()) / grid.resolution_m - 0.5);
      const double c1 = std::ceil((crossings[k + 1] - grid.origin_m.x()) / grid.resolution_m - 0.5);
      const int first = static_cast<int>(std::clamp(c0, 0.0, static_cast<double>(grid.cols)));
      const int last = static_cast<int>(std::clamp(c1, 0.0, static_cast<double>(grid.cols)));
      std::fill(inside.begin() + grid.Index(row, first),
                inside.begin() + grid.Index(row, first) + (last - first), 1);
    }
  }
  return inside;
}

}  // namespace locus::core
