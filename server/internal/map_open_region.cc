#include "server/internal/map_open_region.h"

#include <limits>
#include <utility>

#include "server/subimage_query.h"

namespace locus::server::internal {

std::optional<OpenRegion> OpenRegionOf(const core::LocusMapAccumulator& accumulator,
                                       const core::RegionPrism& prism, double slack_m,
                                       bool corrected) {
  std::optional<core::Polygon2> open_cells = accumulator.OpenCellsBounds();
  if (!open_cells) return std::nullopt;
  OpenRegion open;
  open.prism = core::RegionPrism{std::move(*open_cells), prism.band, prism.region_in_world};
  // The world box of the prism's corners: every open cell's vertical line
  // over the band lies inside it.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& vertex : open.prism.polygon.vertices_m) {
    for (const double z : {prism.band.min_m, prism.band.max_m}) {
      const Eigen::Vector3d world =
          prism.region_in_world * Eigen::Vector3d(vertex.x(), vertex.y(), z);
      lo = lo.cwiseMin(world.head<2>());
      hi = hi.cwiseMax(world.head<2>());
    }
  }
  open.world_min_xy = lo.array() - slack_m;
  open.world_max_xy = hi.array() + slack_m;
  open.check_rectangle = !corrected;
  return open;
}

bool MaySayAnythingOf(const FrameGeometry& frame, const OpenRegion& open) {
  // A frame without valid points has min > max and meets nothing.
  const bool boxes_meet =
      (open.world_min_xy.array() <= frame.points_max_world_m.head<2>().array()).all() &&
      (open.world_max_xy.array() >= frame.points_min_world_m.head<2>().array()).all() &&
      (frame.points_min_world_m.array() <= frame.points_max_world_m.array()).all();
  if (!boxes_meet) return false;
  return !open.check_rectangle ||
         !SubimageRectOf(frame, open.prism, core::SubimageOptions{}).empty();
}

}  // namespace locus::server::internal
