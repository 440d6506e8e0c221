#include "client/planner/foot_disc.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "Eigen/Cholesky"
#include "Eigen/Core"

namespace locus::planner {
namespace {

bool OnMap(const core::GridGeometry& grid, int row, int col) {
  return row >= 0 && row < grid.rows && col >= 0 && col < grid.cols;
}

// Squared distance, in cells, from a cell's centre to the nearest point of
// the cell offset (dr, dc) from it.
double NearestPointSq(int dr, int dc) {
  const double x = std::max(std::abs(dc) - 0.5, 0.0);
  const double y = std::max(std::abs(dr) - 0.5, 0.0);
  return x * x + y * y;
}

bool IsKnown(const core::ElevationMap& map, std::size_t index) {
  return map.LabelAt(index) == core::CellLabel::kKnown && std::isfinite(map.elevation_m[index]);
}

// Fits z = h + gx dx + gy dy to the disc's cells (offsets from the centre).
void FitPlane(const core::ElevationMap& map, int row, int col, int reach_cells,
              double radius_cells_sq, FootDisc& disc) {
  const auto under_foot = [radius_cells_sq](int dr, int dc) {
    return NearestPointSq(dr, dc) < radius_cells_sq;
  };
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double variance_sum = 0.0;
  const double res = map.grid.resolution_m;
  for (int dr = -reach_cells; dr <= reach_cells; ++dr) {
    for (int dc = -reach_cells; dc <= reach_cells; ++dc) {
      if (!under_foot(dr, dc)) continue;
      const std::size_t i = map.grid.Index(row + dr, col + dc);
      const Eigen::Vector3d a(1.0, dc * res, dr * res);
      normal += a * a.transpose();
      rhs += a * map.elevation_m[i];
      const double sigma = std::isfinite(map.stddev_m[i]) ? map.stddev_m[i] : 0.0;
      variance_sum += sigma * sigma;
    }
  }
  const Eigen::Vector3d plane = normal.ldlt().solve(rhs);
  double residual_sq = 0.0;
  double max_residual = 0.0;
  for (int dr = -reach_cells; dr <= reach_cells; ++dr) {
    for (int dc = -reach_cells; dc <= reach_cells; ++dc) {
      if (!under_foot(dr, dc)) continue;
      const double fitted = plane[0] + plane[1] * dc * res + plane[2] * dr * res;
      const double r = map.elevation_m[map.grid.Index(row + dr, col + dc)] - fitted;
      residual_sq += r * r;
      max_residual = std::max(max_residual, std::abs(r));
    }
  }
  disc.max_residual_m = max_residual;
  disc.height_m = plane[0];
  disc.slope_rad = std::atan(std::hypot(plane[1], plane[2]));
  disc.roughness_m = std::sqrt(residual_sq / disc.cells);
  disc.stddev_m = std::sqrt(variance_sum / disc.cells);
}

}  // namespace

FootDisc MeasureFootDisc(const core::ElevationMap& map, int row, int col, double radius_m,
                         double clearance_m) {
  const double res = map.grid.resolution_m;
  // A cell the rim only grazes at a corner or an edge (0.15 m at 5 cm) is
  // not under the foot, whatever the rounding of the division.
  constexpr double kRimToleranceCells = 1e-6;
  const double radius_cells = radius_m / res - kRimToleranceCells;
  const double outer_cells = (radius_m + clearance_m) / res - kRimToleranceCells;
  const double radius_cells_sq = radius_cells * radius_cells;
  const double outer_cells_sq = outer_cells * outer_cells;
  const int reach = static_cast<int>(std::ceil(outer_cells + 0.5));
  FootDisc disc;
  disc.clear = true;
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const double d_sq = NearestPointSq(dr, dc);
      if (d_sq >= outer_cells_sq) continue;
      const bool under_foot = d_sq < radius_cells_sq;
      const bool on_map = OnMap(map.grid, row + dr, col + dc);
      const bool known = on_map && IsKnown(map, map.grid.Index(row + dr, col + dc));
      if (under_foot) {
        ++disc.cells;
        if (known) ++disc.known_cells;
      }
      if (!known) disc.clear = false;
    }
  }
  if (disc.all_known()) {
    FitPlane(map, row, col, static_cast<int>(std::ceil(radius_cells + 0.5)), radius_cells_sq, disc);
  }
  return disc;
}

}  // namespace locus::planner
