#include "core/open_cells.h"

#include <algorithm>
#include <limits>

#include "core/locus_solver/frame_view.h"

namespace locus::core {

std::size_t OpenCells::size() const {
  std::size_t cells = 0;
  for (const Tile& tile : tiles_) cells += tile.cells.size();
  return cells;
}

std::vector<Polygon2> OpenCells::RectanglesReachedBy(const Eigen::Vector3d& points_min_world_m,
                                                     const Eigen::Vector3d& points_max_world_m,
                                                     double extra_slack_m) const {
  std::vector<Polygon2> rectangles;
  if ((points_min_world_m.array() > points_max_world_m.array()).any()) return rectangles;
  const Eigen::Vector2d lo = points_min_world_m.head<2>().array() - extra_slack_m;
  const Eigen::Vector2d hi = points_max_world_m.head<2>().array() + extra_slack_m;
  for (const Tile& tile : tiles_) {
    // (A tile's box is the union of its cells' line boxes.)
    if (!solver::LineBox{tile.lo, tile.hi}.Meets(lo, hi)) continue;
    int row0 = std::numeric_limits<int>::max(), col0 = row0, row1 = -1, col1 = -1;
    for (const Cell& cell : tile.cells) {
      if (!solver::LineBox{cell.line_lo, cell.line_hi}.Meets(lo, hi)) continue;
      row0 = std::min(row0, cell.row);
      row1 = std::max(row1, cell.row);
      col0 = std::min(col0, cell.col);
      col1 = std::max(col1, cell.col);
    }
    if (row1 < 0) continue;
    const double res = grid_.resolution_m;
    const Eigen::Vector2d corner_lo = grid_.origin_m + Eigen::Vector2d(col0 * res, row0 * res);
    const Eigen::Vector2d corner_hi =
        grid_.origin_m + Eigen::Vector2d((col1 + 1) * res, (row1 + 1) * res);
    rectangles.push_back(Polygon2{
        {corner_lo, {corner_hi.x(), corner_lo.y()}, corner_hi, {corner_lo.x(), corner_hi.y()}}});
  }
  return rectangles;
}

}  // namespace locus::core
