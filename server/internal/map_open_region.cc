#include "server/internal/map_open_region.h"

#include <utility>
#include <vector>

#include "server/subimage_query.h"

namespace locus::server::internal {

std::optional<OpenRegion> OpenRegionOf(const core::LocusMapAccumulator& accumulator,
                                       const core::RegionPrism& prism,
                                       double largest_correction_m) {
  core::OpenCells cells = accumulator.Open();
  if (cells.empty()) return std::nullopt;
  OpenRegion open;
  open.cells = std::move(cells);
  open.band = prism.band;
  open.region_in_world = prism.region_in_world;
  open.extra_slack_m = largest_correction_m;
  open.check_rectangle = largest_correction_m == 0.0;
  return open;
}

bool MaySayAnythingOf(const FrameGeometry& frame, const OpenRegion& open) {
  const std::vector<core::Polygon2> reached = open.cells.RectanglesReachedBy(
      frame.points_min_world_m, frame.points_max_world_m, open.extra_slack_m);
  if (reached.empty() || !open.check_rectangle) return !reached.empty();
  for (const core::Polygon2& rectangle : reached) {
    const core::RegionPrism prism{rectangle, open.band, open.region_in_world};
    if (!SubimageRectOf(frame, prism, core::SubimageOptions{}).empty()) return true;
  }
  return false;
}

}  // namespace locus::server::internal
