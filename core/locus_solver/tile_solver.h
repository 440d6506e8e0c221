#ifndef LOCUS_CORE_LOCUS_SOLVER_TILE_SOLVER_H_
#define LOCUS_CORE_LOCUS_SOLVER_TILE_SOLVER_H_

// The map's cells, a tile of 16 x 16 at a time: which frames may see a
// tile (TileCandidates), and the search of its lines in each, newest first
// (CellSolver), fused per cell (cell_fusion.h). LocusMapAccumulator hands
// tiles to its workers.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "core/grid_geometry.h"
#include "core/locus_solver.h"
#include "core/locus_solver/cell_fusion.h"
#include "core/locus_solver/frame_view.h"

namespace locus::core::solver {

// The frames that may say something of some cell of a tile of the grid
// (kTileCells x kTileCells cells), newest first, so that on a large map
// each cell tries only the few frames that can see it. A frame is left out
// of a tile when the tile's column of space over the band is outside its
// field of view, or its world footprint misses the frame's valid points
// (LineMayMeetFrame for every cell at once).
class TileCandidates {
 public:
  static constexpr int kTileCells = 16;

  // The corners of the box holding tile (tile_row, tile_col)'s lines: its
  // cell centres' x-y span over the band (map frame).
  static std::array<Eigen::Vector3d, 8> ColumnCorners(const GridGeometry& grid,
                                                      const ElevationBand& band, int tile_row,
                                                      int tile_col) {
    const Eigen::Vector2d lo = grid.CellCenter(tile_row * kTileCells, tile_col * kTileCells);
    const Eigen::Vector2d hi =
        grid.CellCenter(std::min(grid.rows, (tile_row + 1) * kTileCells) - 1,
                        std::min(grid.cols, (tile_col + 1) * kTileCells) - 1);
    std::array<Eigen::Vector3d, 8> corners;
    for (int k = 0; k < 8; ++k) {
      corners[k] = Eigen::Vector3d((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                                   (k & 4) ? band.max_m : band.min_m);
    }
    return corners;
  }

  // The candidates of every tile of `grid` among `views` (newest first).
  TileCandidates(const GridGeometry& grid, const ElevationBand& band, const Pose3& map_in_world,
                 const std::vector<FrameView>& views);

  const std::vector<int>& ForCell(int row, int col) const {
    return tiles_[static_cast<std::size_t>(row / kTileCells) * tile_cols_ + col / kTileCells];
  }

 private:
  int tile_cols_;
  std::vector<std::vector<int>> tiles_;
};

// Labels the cells of a tile from every view of a batch, each newest first.
struct CellSolver {
  const MapSpec& spec;
  const GridGeometry& grid;
  const ElevationBand& band;
  const std::vector<FrameView>& views;
  const LocusSolverOptions& options;

  // Every cell of one tile of the grid (TileCandidates::kTileCells square,
  // cut to the grid), frame by frame rather than cell by cell: one frame's
  // pixels stay in cache over the tile's lines. Each cell still takes the
  // frames newest first, adding to what older batches left in `cells`
  // (one per grid cell).
  void SolveTile(int tile_row, int tile_col, const TileCandidates& candidates,
                 const std::vector<uint8_t>& inside, std::vector<CellFusion>* cells,
                 std::vector<uint8_t>* frame_used) const;
};

// Worker threads for a map: spawning costs more than small maps take.
int ThreadsFor(int requested, std::size_t cells);

}  // namespace locus::core::solver

#endif  // LOCUS_CORE_LOCUS_SOLVER_TILE_SOLVER_H_
