#ifndef LOCUS_CORE_ELEVATION_MAP_H_
#define LOCUS_CORE_ELEVATION_MAP_H_

#include <cstdint>
#include <vector>

#include "core/grid_geometry.h"
#include "core/pose.h"

namespace locus::core {

// The label of one cell; the values are the wire values.
enum class CellLabel : uint8_t {
  kUnknown = 0,   // outside the polygon or every field of view, or no valid pixel
  kOccluded = 1,  // hidden behind terrain; upper_bound_m bounds its elevation
  kKnown = 2,     // elevation_m (with stddev_m) from the Locus method
};

struct MapStatistics {
  int images_examined = 0;  // frames whose images the solver looked at
  // Frames that see the map's region but were not examined (the server's
  // cap on the frames a map examines; frames older than every cell needed).
  int images_skipped = 0;
  int subimages_used = 0;  // frames that labelled at least one cell
  int64_t cells_unknown = 0;
  int64_t cells_occluded = 0;
  int64_t cells_known = 0;
  double compute_ms = 0.0;
};

// An elevation map over an axis-aligned grid in a map frame; elevation is
// along the map frame's z. Layers are grid.size() long, row-major (see
// GridGeometry); values not meaningful for a cell's label are NaN.
struct ElevationMap {
  GridGeometry grid;
  Pose3 map_in_world = Pose3::Identity();
  std::vector<float> elevation_m;
  std::vector<float> upper_bound_m;
  std::vector<float> stddev_m;
  std::vector<uint8_t> label;  // CellLabel values
  MapStatistics stats;

  // A map of `grid` with every cell UNKNOWN and every value NaN.
  static ElevationMap AllUnknown(const GridGeometry& grid, const Pose3& map_in_world);

  CellLabel LabelAt(std::size_t index) const { return static_cast<CellLabel>(label[index]); }
  // Recounts stats.cells_* from the label layer.
  void CountLabels();
};

}  // namespace locus::core

#endif  // LOCUS_CORE_ELEVATION_MAP_H_
