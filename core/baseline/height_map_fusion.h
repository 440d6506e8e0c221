#ifndef LOCUS_CORE_BASELINE_HEIGHT_MAP_FUSION_H_
#define LOCUS_CORE_BASELINE_HEIGHT_MAP_FUSION_H_

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"

namespace locus::baseline {

// The method a user would otherwise pick: elevation_mapping's per-cell 1-D
// Kalman height filter (Fankhauser et al., "Robot-centric elevation mapping
// with uncertainty estimates", CLAWAR 2014), without its robot-motion
// variance propagation (the simulated poses are exact). It is here to be
// measured against the Locus method, not served.
struct HeightMapFusionOptions {
  // Added to every measurement's height variance (m^2): a floor for pixels
  // whose ray is nearly horizontal.
  double min_variance_m2 = 1e-6;
  // Innovations beyond this many standard deviations are not fused: a
  // measurement that far above the cell resets it, one that far below is
  // ignored (the paper's rule for several heights in one cell).
  double mahalanobis_threshold = 2.5;
};

// Builds a height map for `spec` (polygon, resolution, map_in_world and
// max_images are used; band and policy are not): every valid pixel of every
// frame, oldest first, is projected into the map frame, and the cell its
// point falls in (if inside the polygon) takes a Kalman update of
//   height   z_map of the point,
//   variance (range_stddev_m * |ray_z|)^2 + min_variance_m2,
// ray_z being the map-frame vertical component of the pixel's unit ray.
// With innovation d = |z - h| / sqrt(var_h + var_z): d <= threshold fuses
// by inverse variance; otherwise z > h resets the cell to the measurement
// and z < h is ignored. Cells that no point reached are UNKNOWN; there is no
// OCCLUDED label. stddev_m = sqrt(cell variance).
// Errors as LocusSolver::Solve (INVALID_ARGUMENT for a bad spec,
// RESOURCE_EXHAUSTED for a grid above `max_cells`).
absl::StatusOr<core::ElevationMap> FuseHeightMap(
    const core::MapSpec& spec, absl::Span<const core::PreprocessedFrame* const> frames_newest_first,
    const HeightMapFusionOptions& options = {}, int64_t max_cells = 16'000'000);

}  // namespace locus::baseline

#endif  // LOCUS_CORE_BASELINE_HEIGHT_MAP_FUSION_H_
