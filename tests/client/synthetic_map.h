#ifndef LOCUS_TESTS_CLIENT_SYNTHETIC_MAP_H_
#define LOCUS_TESTS_CLIENT_SYNTHETIC_MAP_H_

// A small map with every label, for the picture and JSON tests.

#include <cstdint>
#include <limits>

#include "core/elevation_map.h"
#include "core/grid_geometry.h"
#include "core/pose.h"

namespace locus::client::testing {

inline constexpr int kRows = 6;
inline constexpr int kCols = 8;

// Row 0: KNOWN, elevation 0.0 .. 0.7 m along x. Row 1: OCCLUDED. Row 2:
// UNKNOWN. Rows 3-5: KNOWN at 0.35 m, except (5, 7) OCCLUDED and (4, 0)
// UNKNOWN.
inline core::ElevationMap SyntheticMap() {
  core::GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(-0.4, -0.3);
  grid.resolution_m = 0.1;
  grid.rows = kRows;
  grid.cols = kCols;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  auto set_known = [&map](int r, int c, float z) {
    const std::size_t i = map.grid.Index(r, c);
    map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
    map.elevation_m[i] = z;
    map.stddev_m[i] = 0.01f;
  };
  auto set_occluded = [&map](int r, int c, float bound) {
    const std::size_t i = map.grid.Index(r, c);
    map.label[i] = static_cast<uint8_t>(core::CellLabel::kOccluded);
    map.upper_bound_m[i] = bound;
  };
  for (int c = 0; c < kCols; ++c) {
    set_known(0, c, 0.1f * c);
    set_occluded(1, c, 0.9f);
  }
  for (int r = 3; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) set_known(r, c, 0.35f);
  }
  set_occluded(5, 7, 1.2f);
  map.label[map.grid.Index(4, 0)] = static_cast<uint8_t>(core::CellLabel::kUnknown);
  map.elevation_m[map.grid.Index(4, 0)] = std::numeric_limits<float>::quiet_NaN();
  map.CountLabels();
  map.stats.images_examined = 4;
  map.stats.images_skipped = 2;
  map.stats.subimages_used = 3;
  map.stats.compute_ms = 12.5;
  return map;
}

}  // namespace locus::client::testing

#endif  // LOCUS_TESTS_CLIENT_SYNTHETIC_MAP_H_
