#ifndef LOCUS_CLIENT_PLANNER_FOOT_DISC_H_
#define LOCUS_CLIENT_PLANNER_FOOT_DISC_H_

// What a map says about the ground under a round foot.

#include <limits>

#include "core/elevation_map.h"

namespace locus::planner {

// The cells of `map` a foot of radius_m centred on cell (row, col) touches
// (some of the cell's area lies within radius_m of the centre: a foot
// whose rim crosses a cell stands partly on it), and those touched by the
// disc of radius_m + clearance_m. Cells beyond the map's edge count as
// UNKNOWN: the map does not know them.
struct FootDisc {
  int cells = 0;        // cells under the foot (on or off the map)
  int known_cells = 0;  // of those, KNOWN with a finite elevation
  // No OCCLUDED or UNKNOWN cell under the foot or within clearance_m of its
  // rim.
  bool clear = false;
  // Least-squares plane z = h + g . (p - centre) through the KNOWN cells
  // under the foot (map frame): its height at the centre, its tilt from
  // the map frame's x-y plane, the RMS of the cells' residuals and the
  // largest residual (an edge or a rock under part of the foot). NaN unless
  // every cell under the foot is KNOWN.
  double height_m = std::numeric_limits<double>::quiet_NaN();
  double slope_rad = std::numeric_limits<double>::quiet_NaN();
  double roughness_m = std::numeric_limits<double>::quiet_NaN();
  double max_residual_m = std::numeric_limits<double>::quiet_NaN();
  // RMS of the KNOWN cells' standard deviations under the foot.
  double stddev_m = std::numeric_limits<double>::quiet_NaN();

  bool all_known() const { return cells > 0 && known_cells == cells; }
};

// `row`, `col` must lie on the map; radius_m > 0 and clearance_m >= 0.
FootDisc MeasureFootDisc(const core::ElevationMap& map, int row, int col, double radius_m,
                         double clearance_m);

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_FOOT_DISC_H_
