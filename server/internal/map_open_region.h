#ifndef LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_
#define LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_

#include <optional>

#include "Eigen/Core"
#include "core/locus_solver.h"
#include "core/subimage.h"
#include "server/footprint_index.h"

namespace locus::server::internal {

// Where a map built batch by batch may still change: the prism over the
// rectangle around its open cells (core::LocusMapAccumulator::
// OpenCellsBounds), and that prism's world x-y bounding box widened by the
// solver's own slack. A map job asks each older frame whether it can say
// anything of it (MaySayAnythingOf) from the index's geometry alone, before
// reading the frame's pixels: over ground the newest frames cover, most of
// the map is settled after a batch or two, and the frames that see only
// settled cells are passed over instead of read from the store and decoded.
struct OpenRegion {
  core::RegionPrism prism;
  Eigen::Vector2d world_min_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d world_max_xy = Eigen::Vector2d::Zero();
  // Whether the frames are examined at the poses the index holds: with an
  // elevation correction applied they are not, and only the box (widened
  // by the correction) is checked.
  bool check_rectangle = true;
};

// The accumulator's open region in the map `prism` (its band and map
// frame), its world box widened by `slack_m`; absent when every cell is
// settled. `slack_m`: the solver's per-line slack (the map's resolution,
// core/locus_solver/line_bounds.cc) plus the largest elevation correction
// applied to the job's frames (a corrected frame's points move by at most
// that); `corrected`: whether any of the job's frames is corrected.
std::optional<OpenRegion> OpenRegionOf(const core::LocusMapAccumulator& accumulator,
                                       const core::RegionPrism& prism, double slack_m,
                                       bool corrected);

// False only when `frame` surely says nothing of any cell of `open`: its
// valid points' world box misses the open region's (the solver's own
// rejection of a cell's line, LineMayMeetFrame, for every open cell at
// once), or the open prism projects outside its image (its subimage
// rectangle over the open prism is empty; not asked of corrected frames).
// Geometry only, no pixel.
bool MaySayAnythingOf(const FrameGeometry& frame, const OpenRegion& open);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_
