#include "tests/server/test_frames.h"

#include <cmath>

#include "core/pose.h"
#include "core/scanner_model.h"
#include "proto/conversions.h"

namespace locus::server::testing {

core::Pose3 TestSensorInBody() {
  return core::PoseFromTranslationRpy(Eigen::Vector3d(0.5, 0.0, 1.5), 0.0, 0.8, 0.0);
}

core::RangeFrame MakePlaneFrame(const PlaneFrameOptions& options) {
  core::RangeFrame frame;
  frame.source_id = options.source_id;
  frame.frame_id = options.frame_id;
  frame.acquired_ns = options.acquired_ns;
  frame.scanner.rows = options.rows;
  frame.scanner.cols = options.cols;
  frame.robot.body_in_world =
      core::PoseFromTranslationRpy(options.body_position_m, 0.0, 0.0, options.body_yaw_rad);
  frame.sensor_in_body = TestSensorInBody();
  frame.sensor_in_world = frame.robot.body_in_world * frame.sensor_in_body;

  const std::size_t pixels = static_cast<std::size_t>(options.rows) * options.cols;
  frame.range_counts.assign(pixels, 0);
  frame.reflectance.assign(pixels, 0);
  const Eigen::Vector3d origin = frame.sensor_in_world.translation();
  const Eigen::Matrix3d rotation = frame.sensor_in_world.rotation();
  const double max_range_m =
      frame.conversion.MetresFromCounts(core::kMaxCounts12Bit) - frame.conversion.scale_m_per_count;
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.cols; ++c) {
      const Eigen::Vector3d direction = rotation * frame.scanner.RayForPixel(r, c);
      if (direction.z() > -1e-9) continue;  // never meets the ground
      const double range_m = (options.ground_z_m - origin.z()) / direction.z();
      if (!(range_m > 0.0 && range_m < max_range_m)) continue;
      const std::size_t i = static_cast<std::size_t>(r) * options.cols + c;
      frame.range_counts[i] = frame.conversion.CountsFromMetres(range_m);
      frame.reflectance[i] = 2000;
    }
  }
  return frame;
}

v1::Frame MakePlaneFrameProto(const PlaneFrameOptions& options) {
  v1::Frame wire;
  proto::FrameToProto(MakePlaneFrame(options), &wire);
  return wire;
}

}  // namespace locus::server::testing
