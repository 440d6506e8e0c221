#ifndef LOCUS_TESTS_CLIENT_PLANNER_GENERATED_MAP_H_
#define LOCUS_TESTS_CLIENT_PLANNER_GENERATED_MAP_H_

// Elevation maps sampled from terrain functions, so the truth is known.

#include <cstdint>
#include <functional>

#include "core/elevation_map.h"

namespace locus::planner::testing {

// A map frame-aligned grid of `rows` x `cols` cells of `resolution_m` with
// its (0, 0) corner at `origin`; every cell KNOWN at height(x, y) of its
// centre, stddev 1 cm.
inline core::ElevationMap SampledMap(Eigen::Vector2d origin, double resolution_m, int rows,
                                     int cols,
                                     const std::function<double(double, double)>& height) {
  core::GridGeometry grid;
  grid.origin_m = origin;
  grid.resolution_m = resolution_m;
  grid.rows = rows;
  grid.cols = cols;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = grid.Index(r, c);
      const Eigen::Vector2d p = grid.CellCenter(r, c);
      map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
      map.elevation_m[i] = static_cast<float>(height(p.x(), p.y()));
      map.stddev_m[i] = 0.01f;
    }
  }
  map.CountLabels();
  return map;
}

// Relabels cell i: OCCLUDED (upper bound 1 m) or UNKNOWN.
inline void SetUnseen(core::ElevationMap& map, std::size_t i, core::CellLabel label) {
  map.label[i] = static_cast<uint8_t>(label);
  map.elevation_m[i] = std::numeric_limits<float>::quiet_NaN();
  map.stddev_m[i] = std::numeric_limits<float>::quiet_NaN();
  map.upper_bound_m[i] =
      label == core::CellLabel::kOccluded ? 1.0f : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace locus::planner::testing

#endif  // LOCUS_TESTS_CLIENT_PLANNER_GENERATED_MAP_H_
