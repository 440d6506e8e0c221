#include "core/grid_geometry.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/polygon.h"

namespace locus::core {

absl::StatusOr<GridGeometry> GridCoveringPolygon(const Polygon2& polygon, double resolution_m,
                                                 int64_t max_cells) {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("resolution_m: must be finite and > 0, got ", resolution_m));
  }
  const auto [lo, hi] = PolygonBounds(polygon);
  const double first_x = std::floor(lo.x() / resolution_m);
  const double first_y = std::floor(lo.y() / resolution_m);
  const double cols = std::max(1.0, std::ceil(hi.x() / resolution_m) - first_x);
  const double rows = std::max(1.0, std::ceil(hi.y() / resolution_m) - first_y);
  if (rows * cols > static_cast<double>(max_cells)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("resolution_m: ", resolution_m, " m over this polygon makes ", rows, " x ",
                     cols, " cells, above the limit of ", max_cells));
  }
  GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(first_x * resolution_m, first_y * resolution_m);
  grid.resolution_m = resolution_m;
  grid.rows = static_cast<int>(rows);
  grid.cols = static_cast<int>(cols);
  return grid;
}

}  // namespace locus::core
