#include "server/subimage_query.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/ground_footprint.h"

namespace locus::server {

uint64_t BytesSavedBySubimage(const core::ScannerModel& scanner, const core::PixelRect& rect) {
  const int64_t full = static_cast<int64_t>(scanner.rows) * scanner.cols;
  return static_cast<uint64_t>(std::max<int64_t>(0, full - rect.pixel_count())) *
         kSubimageBytesPerPixel;
}

core::Polygon2 RegionShadowWorld(const core::Polygon2& polygon, const core::Pose3& region_in_world,
                                 const std::optional<core::ElevationBand>& band) {
  const Eigen::Matrix3d& rotation = region_in_world.linear();
  core::Polygon2 shadow;
  if (std::abs(rotation(2, 2)) > 1.0 - 1e-12) {
    // z along the world's: every height of the prism has the same x-y.
    for (const Eigen::Vector2d& v : polygon.vertices_m) {
      shadow.vertices_m.push_back((region_in_world * Eigen::Vector3d(v.x(), v.y(), 0.0)).head<2>());
    }
    return shadow;
  }
  std::vector<Eigen::Vector2d> corners;
  const std::vector<double> heights =
      band ? std::vector<double>{band->min_m, band->max_m} : std::vector<double>{0.0};
  for (const Eigen::Vector2d& v : polygon.vertices_m) {
    for (double z : heights) {
      corners.push_back((region_in_world * Eigen::Vector3d(v.x(), v.y(), z)).head<2>());
    }
  }
  return core::ConvexHull(std::move(corners));
}

std::optional<core::ElevationBand> BandOverFrames(
    const std::vector<std::shared_ptr<const FrameGeometry>>& frames,
    const core::Pose3& region_in_world, double margin_m) {
  const core::Pose3 world_in_region = region_in_world.inverse();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& frame : frames) {
    const Eigen::Vector3d& min = frame->points_min_world_m;
    const Eigen::Vector3d& max = frame->points_max_world_m;
    if (!(min.array() <= max.array()).all()) continue;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? max.x() : min.x(), (corner & 2) ? max.y() : min.y(),
                              (corner & 4) ? max.z() : min.z());
      const double z = (world_in_region * p).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  if (!(lo <= hi)) return std::nullopt;
  return core::ElevationBand{lo - margin_m, hi + margin_m};
}

}  // namespace locus::server
