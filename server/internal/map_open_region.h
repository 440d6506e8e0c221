#ifndef LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_
#define LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_

#include <optional>

#include "core/locus_solver.h"
#include "core/open_cells.h"
#include "core/subimage.h"
#include "server/footprint_index.h"

namespace locus::server::internal {

// Where a map built batch by batch may still change: its open cells
// (core::LocusMapAccumulator::Open) in the map's prism (its band and map
// frame). A map job asks each older frame whether it can say anything of
// them (MaySayAnythingOf) from the index's geometry alone, before reading
// the frame's pixels: over ground the newest frames cover, most of the map
// is settled after a batch or two, and the frames that reach only settled
// cells, or open cells beyond every frame's points (at the edge of the
// seen ground), are passed over instead of read from the store and decoded.
struct OpenRegion {
  core::OpenCells cells;
  core::ElevationBand band;
  core::Pose3 region_in_world = core::Pose3::Identity();
  // Added to the solver's slack around each open cell's line: the largest
  // elevation correction applied to the job's frames (a corrected frame's
  // points move by at most that).
  double extra_slack_m = 0.0;
  // Whether the frames are examined at the poses the index holds: with an
  // elevation correction applied they are not, and only the boxes are
  // checked.
  bool check_rectangle = true;
};

// The accumulator's open region in the map `prism`; absent when every cell
// is settled. `largest_correction_m`: the largest elevation correction
// applied to the job's frames (0 when none is).
std::optional<OpenRegion> OpenRegionOf(const core::LocusMapAccumulator& accumulator,
                                       const core::RegionPrism& prism, double largest_correction_m);

// False only when `frame` surely says nothing of any open cell: its valid
// points' world box misses the line of every one of them (the solver's own
// rejection, LineMayMeetFrame), or the prisms over the rectangles around
// the open cells it reaches (one a tile) all project outside its image
// (their subimage rectangles are empty; not asked of corrected frames).
// Geometry only, no pixel.
bool MaySayAnythingOf(const FrameGeometry& frame, const OpenRegion& open);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_OPEN_REGION_H_
