// The open cells of a map built batch by batch (LocusMapAccumulator::Open)
// tell which of them a frame can reach from its valid points' world box
// alone (OpenCells::RectanglesReachedBy), which is what lets the server pass
// older frames over unread. The property, over a simulated walk and a
// concave polygon: for every frame's box, with and without extra slack,
// the rectangles are exactly one per tile around the cells that are still
// open (not KNOWN under the newest policy) and whose vertical line, widened
// by a resolution, meets the box; an empty box reaches nothing.

#include "core/open_cells.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "core/grid_geometry.h"
#include "core/locus_solver.h"
#include "core/polygon.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AcquireAndPreprocess;
using ::locus::testing::IsOk;

MapSpec NotchedSpec() {
  MapSpec spec;
  spec.polygon = Polygon2{{{1.5, -3.0}, {12.0, -3.0}, {12.0, 3.0}, {6.0, 0.0}, {1.5, 3.0}}};
  spec.resolution_m = 0.1;
  spec.band = ElevationBand{-1.0, 1.5};
  spec.policy = MapPolicy::kNewest;
  return spec;
}

// (row0, col0, row1, col1) of each rectangle, in cells of `grid`, sorted.
using CellBox = std::array<int, 4>;
std::vector<CellBox> InCells(const std::vector<Polygon2>& rectangles, const GridGeometry& grid) {
  std::vector<CellBox> boxes;
  for (const Polygon2& rectangle : rectangles) {
    const auto [lo, hi] = PolygonBounds(rectangle);
    const Eigen::Vector2d first = (lo - grid.origin_m) / grid.resolution_m;
    const Eigen::Vector2d last = (hi - grid.origin_m) / grid.resolution_m;
    boxes.push_back(
        {static_cast<int>(std::lround(first.y())), static_cast<int>(std::lround(first.x())),
         static_cast<int>(std::lround(last.y())) - 1, static_cast<int>(std::lround(last.x())) - 1});
  }
  std::sort(boxes.begin(), boxes.end());
  return boxes;
}

// The same, worked out cell by cell: a vertical line in a level map frame
// spans its centre's x-y, widened by the resolution on every side.
std::vector<CellBox> Expected(const ElevationMap& map, const std::vector<uint8_t>& inside,
                              const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const GridGeometry& grid = map.grid;
  std::map<std::pair<int, int>, CellBox> by_tile;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t index = grid.Index(r, c);
      if (!inside[index] || map.LabelAt(index) == CellLabel::kKnown) continue;
      const Eigen::Vector2d centre = grid.CellCenter(r, c);
      const double slack = grid.resolution_m;
      if (centre.x() - slack > hi.x() || centre.x() + slack < lo.x() ||
          centre.y() - slack > hi.y() || centre.y() + slack < lo.y()) {
        continue;
      }
      const std::pair<int, int> tile{r / OpenCells::kTileCells, c / OpenCells::kTileCells};
      auto [it, fresh] = by_tile.try_emplace(tile, CellBox{r, c, r, c});
      CellBox& box = it->second;
      box = {std::min(box[0], r), std::min(box[1], c), std::max(box[2], r), std::max(box[3], c)};
    }
  }
  std::vector<CellBox> boxes;
  for (const auto& [tile, box] : by_tile) boxes.push_back(box);
  std::sort(boxes.begin(), boxes.end());
  return boxes;
}

TEST(OpenCells, AFrameReachesExactlyTheOpenCellsWhoseLinesMeetItsPointsBox) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 3);
  auto frames = AcquireAndPreprocess(walk, 10);
  ASSERT_THAT(frames, IsOk());
  const MapSpec spec = NotchedSpec();
  const auto newest = absl::MakeConstSpan(frames->newest_first).subspan(0, 3);
  // Two accumulators given the same newest frames: one tells the open
  // cells, the other's map which cells are KNOWN (settled under newest).
  absl::StatusOr<LocusMapAccumulator> asked = LocusMapAccumulator::Create(spec);
  absl::StatusOr<LocusMapAccumulator> finished = LocusMapAccumulator::Create(spec);
  ASSERT_THAT(asked, IsOk());
  ASSERT_THAT(finished, IsOk());
  ASSERT_THAT(asked->Add(newest), IsOk());
  ASSERT_THAT(finished->Add(newest), IsOk());
  const OpenCells open = asked->Open();
  const ElevationMap map = std::move(*finished).Finish();
  const std::vector<uint8_t> inside = RasterizePolygon(spec.polygon, map.grid);
  const auto inside_cells = static_cast<std::size_t>(std::count(inside.begin(), inside.end(), 1));
  ASSERT_GT(map.stats.cells_known, 500);
  EXPECT_EQ(open.size(), inside_cells - map.stats.cells_known);

  int reaching = 0, missing = 0;
  for (const PreprocessedFrame* frame : frames->newest_first) {
    for (const double extra_slack_m : {0.0, 0.3}) {
      const Eigen::Vector2d lo = frame->points_min_world_m.head<2>().array() - extra_slack_m;
      const Eigen::Vector2d hi = frame->points_max_world_m.head<2>().array() + extra_slack_m;
      const std::vector<CellBox> got =
          InCells(open.RectanglesReachedBy(frame->points_min_world_m, frame->points_max_world_m,
                                           extra_slack_m),
                  map.grid);
      EXPECT_EQ(got, Expected(map, inside, lo, hi));
      (got.empty() ? missing : reaching) += 1;
    }
  }
  EXPECT_GT(reaching, 0);
  // A box of no points (min > max) reaches nothing.
  EXPECT_TRUE(
      open.RectanglesReachedBy(Eigen::Vector3d::Constant(1.0), Eigen::Vector3d::Constant(-1.0), 0.0)
          .empty());
  // Nor does one beside the map, until the extra slack brings it within a
  // resolution of the nearest open cell's centre.
  const Eigen::Vector3d beside_lo(13.0, -1.0, 0.0), beside_hi(14.0, 1.0, 0.0);
  EXPECT_TRUE(open.RectanglesReachedBy(beside_lo, beside_hi, 0.0).empty());
  EXPECT_EQ(InCells(open.RectanglesReachedBy(beside_lo, beside_hi, 1.0), map.grid),
            Expected(map, inside, {12.0, -2.0}, {15.0, 2.0}));
  std::printf("%zu open cells of %zu; %d frame boxes reach some, %d none\n", open.size(),
              inside_cells, reaching, missing);
}

}  // namespace
}  // namespace locus::core
