#ifndef LOCUS_CLIENT_PLANNER_FOOT_DISC_H_
#define LOCUS_CLIENT_PLANNER_FOOT_DISC_H_

// What a map says about the ground under a round foot.

#include <limits>

#include "core/elevation_map.h"

namespace locus::planner {

// The cells of `map` whose centres lie within radius_m of the centre of
// cell (row, col), and the ring beyond them up to radius_m + clearance_m.
// Cells beyond the map's edge count as UNKNOWN: the map does not know them.
struct FootDisc {
  int cells = 0;          // cells under the foot (on or off the map)
  int known_cells = 0;    // of those, KNOWN with a finite elevation
  // No OCCLUDED or UNKNOWN cell under the foot or within clearance_m of its
  // rim.
  bool clear = false;
  // Least-squares plane z = h + g . (p - centre) through the KNOWN cells
  // under the foot (map frame): its height at the centre, its tilt from
  // the map frame's x-y plane and the RMS of the cells' residuals. NaN
  // unless every cell under the foot is KNOWN.
  double height_m = std::numeric_limits<double>::quiet_NaN();
  double slope_rad = std::numeric_limits<double>::quiet_NaN();
  double roughness_m = std::numeric_limits<double>::quiet_NaN();
  // RMS of the KNOWN cells' standard deviations under the foot.
  double stddev_m = std::numeric_limits<double>::quiet_NaN();

  bool all_known() const { return cells > 0 && known_cells == cells; }
};

// `row`, `col` must lie on the map; radius_m > 0 and clearance_m >= 0.
FootDisc MeasureFootDisc(const core::ElevationMap& map, int row, int col, double radius_m,
                         double clearance_m);

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_FOOT_DISC_H_
