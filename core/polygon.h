#ifndef LOCUS_CORE_POLYGON_H_
#define LOCUS_CORE_POLYGON_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/grid_geometry.h"
#include "core/pose.h"  // kMaxCoordinateM

namespace locus::core {

// A simple polygon in the x-y plane of some frame, vertices in metres, in
// order (either winding). Convex and concave polygons are both allowed.
struct Polygon2 {
  std::vector<Eigen::Vector2d> vertices_m;
};

// Most vertices a polygon may have: a region of interest, not a survey
// (rasterising costs rows x vertices).
inline constexpr std::size_t kMaxPolygonVertices = 4096;

// OK for 3 to kMaxPolygonVertices vertices, each coordinate within
// +-kMaxCoordinateM, enclosing a non-zero area; INVALID_ARGUMENT naming
// `field` (or "<field>[i]" for a vertex; core::FieldError) otherwise.
absl::Status ValidatePolygon(const Polygon2& polygon, absl::string_view field);

// Axis-aligned bounds of the vertices: (min, max).
std::pair<Eigen::Vector2d, Eigen::Vector2d> PolygonBounds(const Polygon2& polygon);

// Even-odd rule: true when `point` lies inside `polygon` (a point on an
// edge may go either way).
bool PolygonContainsPoint(const Polygon2& polygon, const Eigen::Vector2d& point);

// True when the closed segment from `a` to `b` and the polygon (its
// inside or its boundary) share a point.
bool SegmentMeetsPolygon(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Polygon2& polygon);

// True when the closed segments ab and cd share a point.
bool SegmentsMeet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                  const Eigen::Vector2d& d);

// Scan-line rasterisation: returns grid.size() bytes, 1 where the cell
// centre lies inside the polygon (even-odd rule), 0 elsewhere. Costs
// O(rows * vertices + cells), never a point-in-polygon test per cell.
std::vector<uint8_t> RasterizePolygon(const Polygon2& polygon, const GridGeometry& grid);

}  // namespace locus::core

#endif  // LOCUS_CORE_POLYGON_H_
