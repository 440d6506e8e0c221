#include "core/baseline/height_map_fusion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/grid_geometry.h"
#include "core/polygon.h"
#include "core/status_macros.h"

namespace locus::baseline {

absl::StatusOr<core::ElevationMap> FuseHeightMap(
    const core::MapSpec& spec, absl::Span<const core::PreprocessedFrame* const> frames_newest_first,
    const HeightMapFusionOptions& options, int64_t max_cells) {
  const auto start = std::chrono::steady_clock::now();
  LOCUS_RETURN_IF_ERROR(core::ValidateMapSpec(spec));
  LOCUS_ASSIGN_OR_RETURN(const core::GridGeometry grid,
                         core::GridCoveringPolygon(spec.polygon, spec.resolution_m, max_cells));
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, spec.map_in_world);
  absl::Span<const core::PreprocessedFrame* const> frames = frames_newest_first;
  if (spec.max_images > 0 && frames.size() > static_cast<std::size_t>(spec.max_images)) {
    frames = frames.subspan(0, spec.max_images);
  }
  map.stats.images_examined = static_cast<int>(frames.size());
  const std::vector<uint8_t> inside = core::RasterizePolygon(spec.polygon, grid);
  std::vector<double> height(grid.size(), 0.0), variance(grid.size(), -1.0);
  const core::Pose3 world_in_map = spec.map_in_world.inverse();
  const double inv_res = 1.0 / grid.resolution_m;
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
    const core::PreprocessedFrame& frame = **it;
    if (frame.valid_pixels == 0) continue;
    const core::Pose3 sensor_in_map = world_in_map * frame.frame.sensor_in_world;
    const Eigen::Matrix3d rotation = sensor_in_map.linear();
    const Eigen::Vector3d origin = sensor_in_map.translation();
    const double sigma_r = frame.frame.conversion.range_stddev_m;
    bool used = false;
    for (int r = 0; r < frame.range_m.rows; ++r) {
      for (int c = 0; c < frame.range_m.cols; ++c) {
        const float range = frame.range_m(r, c);
        if (!std::isfinite(range)) continue;
        const Eigen::Vector3d ray = rotation * frame.frame.scanner.RayForPixel(r, c);
        const Eigen::Vector3d p = origin + static_cast<double>(range) * ray;
        const double fc = std::floor((p.x() - grid.origin_m.x()) * inv_res);
        const double fr = std::floor((p.y() - grid.origin_m.y()) * inv_res);
        if (fc < 0 || fr < 0 || fc >= grid.cols || fr >= grid.rows) continue;
        const std::size_t i = grid.Index(static_cast<int>(fr), static_cast<int>(fc));
        if (!inside[i]) continue;
        used = true;
        const double sigma_z = sigma_r * std::abs(ray.z());
        const double var_z = sigma_z * sigma_z + options.min_variance_m2;
        if (variance[i] < 0.0) {
          height[i] = p.z();
          variance[i] = var_z;
          continue;
        }
        const double innovation = p.z() - height[i];
        const double gate = options.mahalanobis_threshold;
        if (innovation * innovation > gate * gate * (variance[i] + var_z)) {
          if (innovation > 0.0) {
            height[i] = p.z();
            variance[i] = var_z;
          }
          continue;
        }
        height[i] = (var_z * height[i] + variance[i] * p.z()) / (variance[i] + var_z);
        variance[i] = variance[i] * var_z / (variance[i] + var_z);
      }
    }
    if (used) ++map.stats.subimages_used;
  }
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (variance[i] < 0.0) continue;
    map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
    map.elevation_m[i] = static_cast<float>(height[i]);
    map.stddev_m[i] = static_cast<float>(std::sqrt(variance[i]));
  }
  map.CountLabels();
  map.stats.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace locus::baseline
