#include "core/locus_solver/tile_solver.h"

#include <algorithm>
#include <limits>
#include <thread>

namespace locus::core::solver {

TileCandidates::TileCandidates(const GridGeometry& grid, const ElevationBand& band,
                               const Pose3& map_in_world, const std::vector<FrameView>& views)
    : tile_cols_((grid.cols + kTileCells - 1) / kTileCells) {
  const int tile_rows = (grid.rows + kTileCells - 1) / kTileCells;
  tiles_.resize(static_cast<std::size_t>(tile_rows) * tile_cols_);
  const double slack_m = grid.resolution_m;
  for (int tr = 0; tr < tile_rows; ++tr) {
    for (int tc = 0; tc < tile_cols_; ++tc) {
      const std::array<Eigen::Vector3d, 8> corners = ColumnCorners(grid, band, tr, tc);
      Eigen::Vector2d world_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector2d world_hi = -world_lo;
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector2d world = (map_in_world * corners[k]).head<2>();
        world_lo = world_lo.cwiseMin(world);
        world_hi = world_hi.cwiseMax(world);
      }
      world_lo.array() -= slack_m;
      world_hi.array() += slack_m;
      std::vector<int>& candidates = tiles_[static_cast<std::size_t>(tr) * tile_cols_ + tc];
      for (std::size_t k = 0; k < views.size(); ++k) {
        const PreprocessedFrame& frame = views[k].frame();
        if (frame.valid_pixels == 0 ||
            (world_lo.array() > frame.points_max_world_m.head<2>().array()).any() ||
            (world_hi.array() < frame.points_min_world_m.head<2>().array()).any() ||
            !views[k].MaySeeHull(corners)) {
          continue;
        }
        candidates.push_back(static_cast<int>(k));
      }
    }
  }
}

void CellSolver::SolveTile(int tile_row, int tile_col, const TileCandidates& candidates,
                           const std::vector<uint8_t>& inside, std::vector<CellFusion>* cells,
                           std::vector<uint8_t>* frame_used) const {
  const int row0 = tile_row * TileCandidates::kTileCells;
  const int col0 = tile_col * TileCandidates::kTileCells;
  const int rows = std::min(grid.rows - row0, TileCandidates::kTileCells);
  const int cols = std::min(grid.cols - col0, TileCandidates::kTileCells);
  int wanting = rows * cols;  // cells whose answer may still change
  const std::array<Eigen::Vector3d, 8> corners =
      TileCandidates::ColumnCorners(grid, band, tile_row, tile_col);
  for (const int k : candidates.ForCell(row0, col0)) {
    if (wanting == 0) break;
    wanting = 0;
    const bool in_image = views[k].HullInImage(corners);
    bool near_start = false;  // SearchLine's, from line to line of this frame
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const std::size_t index = grid.Index(row0 + r, col0 + c);
        CellFusion& fusion = (*cells)[index];
        if (!inside[index] || !fusion.WantsMore(spec.policy, options.settle_views)) continue;
        ++wanting;
        const Eigen::Vector2d xy = grid.CellCenter(row0 + r, col0 + c);
        if (!LineMayMeetFrame(views[k].frame(), spec.map_in_world, xy, band, grid.resolution_m)) {
          continue;
        }
        const CellEvidence evidence =
            views[k].SearchLine(xy, band, options.step_pixels, in_image, &near_start);
        if (evidence.looked || evidence.label != CellLabel::kUnknown) fusion.CountLook();
        if (evidence.label == CellLabel::kUnknown) continue;
        fusion.CountView();
        (*frame_used)[k] = 1;
        fusion.Add(evidence);
      }
    }
  }
}

int ThreadsFor(int requested, std::size_t cells) {
  constexpr std::size_t kCellsPerThread = 20'000;
  const int available = requested > 0
                            ? requested
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp<std::size_t>(cells / kCellsPerThread, 1, available));
}

}  // namespace locus::core::solver
