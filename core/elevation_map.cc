#include "core/elevation_map.h"

#include <limits>

namespace locus::core {

ElevationMap ElevationMap::AllUnknown(const GridGeometry& grid, const Pose3& map_in_world) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  ElevationMap map;
  map.grid = grid;
  map.map_in_world = map_in_world;
  map.elevation_m.assign(grid.size(), kNaN);
  map.upper_bound_m.assign(grid.size(), kNaN);
  map.stddev_m.assign(grid.size(), kNaN);
  map.label.assign(grid.size(), static_cast<uint8_t>(CellLabel::kUnknown));
  map.CountLabels();
  return map;
}

void ElevationMap::CountLabels() {
  stats.cells_unknown = stats.cells_occluded = stats.cells_known = 0;
  for (uint8_t l : label) {
    switch (static_cast<CellLabel>(l)) {
      case CellLabel::kUnknown:
        ++stats.cells_unknown;
        break;
      case CellLabel::kOccluded:
        ++stats.cells_occluded;
        break;
      case CellLabel::kKnown:
        ++stats.cells_known;
        break;
    }
  }
}

}  // namespace locus::core
