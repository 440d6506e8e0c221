#ifndef LOCUS_CORE_OPEN_CELLS_H_
#define LOCUS_CORE_OPEN_CELLS_H_

// The cells of a map built batch by batch that an older frame may still
// change (LocusMapAccumulator::Open), and which of them a frame can reach
// at all, from its valid points' world box alone: what lets a map job pass
// over, without reading their pixels, the older frames that can say
// nothing of any of them.

#include <cstddef>
#include <vector>

#include "Eigen/Core"
#include "core/grid_geometry.h"
#include "core/polygon.h"

namespace locus::core {

class OpenCells {
 public:
  // Grid cells (row, col) count by tile: cells of one tile share a
  // rectangle.
  static constexpr int kTileCells = 16;

  bool empty() const { return tiles_.empty(); }
  std::size_t size() const;

  // The map-frame rectangles (cell edges), at most one a tile of
  // kTileCells x kTileCells cells, around the open cells whose vertical
  // line over the map's band, in the world x-y plane and widened by the
  // solver's slack, meets the x-y box of a frame's valid points
  // [points_min_world_m, points_max_world_m] widened by `extra_slack_m`
  // (>= 0). Empty when it meets none (or the box is empty, min > max):
  // the solver itself rejects each of their lines in that frame
  // (solver::LineMayMeetFrame), so the frame can say nothing of them.
  std::vector<Polygon2> RectanglesReachedBy(const Eigen::Vector3d& points_min_world_m,
                                            const Eigen::Vector3d& points_max_world_m,
                                            double extra_slack_m) const;

 private:
  friend class LocusMapAccumulator;
  struct Cell {
    int row, col;
    Eigen::Vector2d line_lo, line_hi;  // world x-y box of its line, slack included
  };
  struct Tile {
    Eigen::Vector2d lo, hi;  // the box around its cells' line boxes
    std::vector<Cell> cells;
  };
  GridGeometry grid_;
  std::vector<Tile> tiles_;
};

}  // namespace locus::core

#endif  // LOCUS_CORE_OPEN_CELLS_H_
