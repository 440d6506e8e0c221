#ifndef LOCUS_CORE_GRID_GEOMETRY_H_
#define LOCUS_CORE_GRID_GEOMETRY_H_

#include <cstddef>
#include <cstdint>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace locus::core {

struct Polygon2;

// An axis-aligned grid in the x-y plane of a map frame.
//
//   row (r) runs along +y, col (c) along +x; cell (0, 0) is the one at
//   minimum x and minimum y; `origin_m` is that cell's outer corner. Cell
//   (r, c) covers [origin.x + c*res, origin.x + (c+1)*res) x
//   [origin.y + r*res, origin.y + (r+1)*res); storage is row-major.
struct GridGeometry {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double resolution_m = 0.0;
  int rows = 0;
  int cols = 0;

  std::size_t size() const { return static_cast<std::size_t>(rows) * cols; }
  std::size_t Index(int row, int col) const { return static_cast<std::size_t>(row) * cols + col; }
  Eigen::Vector2d CellCenter(int row, int col) const {
    return origin_m + Eigen::Vector2d((col + 0.5) * resolution_m, (row + 0.5) * resolution_m);
  }
};

// The smallest grid whose cell corners are integer multiples of
// `resolution_m` (so maps at one resolution share cells whatever their
// polygon) that covers the polygon. INVALID_ARGUMENT naming `resolution_m`
// when it is not finite and > 0, RESOURCE_EXHAUSTED when the grid would
// exceed `max_cells`. The polygon must already be valid.
absl::StatusOr<GridGeometry> GridCoveringPolygon(const Polygon2& polygon, double resolution_m,
                                                 int64_t max_cells);

}  // namespace locus::core

#endif  // LOCUS_CORE_GRID_GEOMETRY_H_
