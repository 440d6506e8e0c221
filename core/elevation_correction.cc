#include "core/elevation_correction.h"

namespace locus::core {

Eigen::Vector3d CorrectionShiftInWorld(const RangeFrame& frame, double delta_z_m) {
  return frame.robot.body_in_world.linear() * Eigen::Vector3d(0.0, 0.0, delta_z_m);
}

PreprocessedFrame WithElevationCorrection(const PreprocessedFrame& frame, double delta_z_m) {
  PreprocessedFrame corrected = frame;
  const Eigen::Vector3d shift = CorrectionShiftInWorld(frame.frame, delta_z_m);
  corrected.frame.sensor_in_body.translation().z() += delta_z_m;
  corrected.frame.sensor_in_world =
      frame.frame.robot.body_in_world * corrected.frame.sensor_in_body;
  corrected.world_in_sensor = corrected.frame.sensor_in_world.inverse();
  if (frame.valid_pixels > 0) {
    corrected.points_min_world_m += shift;
    corrected.points_max_world_m += shift;
  }
  return corrected;
}

}  // namespace locus::core
