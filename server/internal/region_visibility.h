#ifndef LOCUS_SERVER_INTERNAL_REGION_VISIBILITY_H_
#define LOCUS_SERVER_INTERNAL_REGION_VISIBILITY_H_

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"

namespace locus::server::internal {

// Whether `frame` can see the map region of `spec`: some valid pixel of the
// frame lies in the subimage of the region's prism (core::SubimageRect:
// the polygon x band in the map frame spec.map_in_world). Without a band in
// the spec, the prism spans the frame's own valid points (in the map frame)
// widened by `band_margin_m`, as the solver's default band does. A frame
// whose rays pass over the region to ground beyond it sees it too (its
// free space bounds the region's occluded cells). False for a frame with
// no valid pixel.
//
// WatchElevationMap asks this of each newly stored frame: only a frame
// that can see the region is worth a new map.
bool FrameSeesRegion(const core::PreprocessedFrame& frame, const core::MapSpec& spec,
                     double band_margin_m);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_REGION_VISIBILITY_H_
