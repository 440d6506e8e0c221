#include "sensor_bridge/sim/visibility.h"

#include <optional>

#include "sensor_bridge/sim/internal/check.h"

namespace locus::sim {

VisibilityOracle::VisibilityOracle(const HeightField& terrain, const core::ScannerModel& scanner,
                                   double max_range_m, VisibilityOptions options)
    : terrain_(&terrain), scanner_(scanner), max_range_m_(max_range_m), options_(options) {
  internal::CheckOk(scanner_.Validate(), "VisibilityOracle");
}

PointVisibility VisibilityOracle::Classify(const core::Pose3& sensor_in_world, double x_m,
                                           double y_m) const {
  return Classify(sensor_in_world, sensor_in_world.inverse(), x_m, y_m);
}

PointVisibility VisibilityOracle::Classify(const core::Pose3& sensor_in_world,
                                           const core::Pose3& world_in_sensor, double x_m,
                                           double y_m) const {
  if (!terrain_->Contains(x_m, y_m)) return PointVisibility::kOutOfView;
  const Eigen::Vector3d target(x_m, y_m, terrain_->HeightAt(x_m, y_m));
  const std::optional<core::PixelProjection> pixel = scanner_.Project(world_in_sensor * target);
  if (!pixel || !scanner_.Contains(pixel->row, pixel->col) || pixel->range_m > max_range_m_) {
    return PointVisibility::kOutOfView;
  }
  const Eigen::Vector3d origin = sensor_in_world.translation();
  const Eigen::Vector3d lifted = target + Eigen::Vector3d(0.0, 0.0, options_.tolerance_m);
  const Eigen::Vector3d to_target = lifted - origin;
  const double distance_m = to_target.norm();
  const double clear_to_m = distance_m - options_.tolerance_m;
  if (clear_to_m <= 0.0) return PointVisibility::kVisible;
  const std::optional<double> hit =
      terrain_->IntersectRay(origin, to_target / distance_m, clear_to_m);
  return hit.has_value() ? PointVisibility::kOccluded : PointVisibility::kVisible;
}

}  // namespace locus::sim
