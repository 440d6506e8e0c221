#include "server/internal/region_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/Core"
#include "core/subimage.h"

namespace locus::server::internal {
namespace {

// The z span, in the map frame, of the frame's world box of valid points.
core::ElevationBand PointsBandInMap(const core::PreprocessedFrame& frame,
                                    const core::Pose3& map_in_world, double margin_m) {
  const core::Pose3 world_in_map = map_in_world.inverse();
  double min_z = std::numeric_limits<double>::infinity();
  double max_z = -min_z;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d world(
        (corner & 1) ? frame.points_max_world_m.x() : frame.points_min_world_m.x(),
        (corner & 2) ? frame.points_max_world_m.y() : frame.points_min_world_m.y(),
        (corner & 4) ? frame.points_max_world_m.z() : frame.points_min_world_m.z());
    const double z = (world_in_map * world).z();
    min_z = std::min(min_z, z);
    max_z = std::max(max_z, z);
  }
  return core::ElevationBand{min_z - margin_m, max_z + margin_m};
}

bool AnyValidPixel(const core::PreprocessedFrame& frame, const core::PixelRect& rect) {
  for (int r = rect.row_offset; r < rect.row_offset + rect.rows; ++r) {
    const float* row = frame.range_m[r];
    for (int c = rect.col_offset; c < rect.col_offset + rect.cols; ++c) {
      if (!std::isnan(row[c])) return true;
    }
  }
  return false;
}

}  // namespace

bool FrameSeesRegion(const core::PreprocessedFrame& frame, const core::MapSpec& spec,
                     double band_margin_m) {
  if (frame.valid_pixels == 0 ||
      (frame.points_min_world_m.array() > frame.points_max_world_m.array()).any()) {
    return false;
  }
  core::RegionPrism prism;
  prism.polygon = spec.polygon;
  prism.region_in_world = spec.map_in_world;
  prism.band = spec.band.has_value()
                   ? *spec.band
                   : PointsBandInMap(frame, spec.map_in_world, std::max(band_margin_m, 0.01));
  const core::PixelRect rect =
      core::SubimageRect(frame.frame.scanner, frame.frame.sensor_in_world, prism);
  return !rect.empty() && AnyValidPixel(frame, rect);
}

}  // namespace locus::server::internal
