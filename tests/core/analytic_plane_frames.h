#ifndef LOCUS_TESTS_CORE_ANALYTIC_PLANE_FRAMES_H_
#define LOCUS_TESTS_CORE_ANALYTIC_PLANE_FRAMES_H_

// Frames of an infinite plane, ray-cast in closed form: an oracle that owes
// nothing to the simulator.

#include <cmath>

#include "core/pose.h"
#include "core/range_frame.h"

namespace locus::testing {

// z = height_m + slope * (x * cos(azimuth) + y * sin(azimuth)), world frame.
struct AnalyticPlane {
  double height_m = 0.0;
  double slope_rad = 0.0;
  double uphill_azimuth_rad = 0.0;

  double HeightAt(double x, double y) const {
    return height_m + std::tan(slope_rad) *
                          (x * std::cos(uphill_azimuth_rad) + y * std::sin(uphill_azimuth_rad));
  }
};

// A body 2 m above the plane under it, scanner 1.5 m above the body and
// pitched 55 degrees down: the Ambler-like mount. `image_side_px` > 0 sets
// the image's rows and columns (the scanner's default otherwise); the
// ranges are exact whatever noise `declared_range_stddev_m` declares.
inline core::RangeFrame RenderPlaneFrame(const AnalyticPlane& plane, const Eigen::Vector2d& body_xy,
                                         double body_yaw_rad, uint64_t frame_id,
                                         int image_side_px = 0,
                                         double declared_range_stddev_m = 0.003) {
  core::RangeFrame frame;
  frame.source_id = "analytic";
  frame.frame_id = frame_id;
  frame.acquired_ns = static_cast<int64_t>(frame_id) * 2'000'000'000;
  frame.conversion.range_stddev_m = declared_range_stddev_m;
  if (image_side_px > 0) {
    frame.scanner.rows = image_side_px;
    frame.scanner.cols = image_side_px;
  }
  const double body_z = plane.HeightAt(body_xy.x(), body_xy.y()) + 2.0;
  frame.robot.body_in_world = core::PoseFromTranslationRpy(
      Eigen::Vector3d(body_xy.x(), body_xy.y(), body_z), 0.0, 0.0, body_yaw_rad);
  frame.sensor_in_body =
      core::PoseFromTranslationRpy(Eigen::Vector3d(0.5, 0.0, 1.5), 0.0, 55.0 * M_PI / 180.0, 0.0);
  frame.sensor_in_world = frame.robot.body_in_world * frame.sensor_in_body;
  // Plane as n . p = d with n = (-tan(s) cos(a), -tan(s) sin(a), 1).
  const double t = std::tan(plane.slope_rad);
  const Eigen::Vector3d n(-t * std::cos(plane.uphill_azimuth_rad),
                          -t * std::sin(plane.uphill_azimuth_rad), 1.0);
  const double d = plane.height_m;
  const Eigen::Vector3d origin = frame.sensor_in_world.translation();
  const std::size_t pixels = static_cast<std::size_t>(frame.scanner.rows) * frame.scanner.cols;
  frame.range_counts.assign(pixels, 0);
  frame.reflectance.assign(pixels, 0);
  for (int r = 0; r < frame.scanner.rows; ++r) {
    for (int c = 0; c < frame.scanner.cols; ++c) {
      const Eigen::Vector3d dir = frame.sensor_in_world.linear() * frame.scanner.RayForPixel(r, c);
      const double denom = n.dot(dir);
      if (std::abs(denom) < 1e-9) continue;
      const double range = (d - n.dot(origin)) / denom;
      if (range <= 0.0 || range >= frame.conversion.ambiguity_interval_m) continue;
      const std::size_t i = static_cast<std::size_t>(r) * frame.scanner.cols + c;
      frame.range_counts[i] = frame.conversion.CountsFromMetres(range);
      frame.reflectance[i] = 2000;
    }
  }
  return frame;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_CORE_ANALYTIC_PLANE_FRAMES_H_
