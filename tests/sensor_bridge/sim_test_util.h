#ifndef LOCUS_TESTS_SENSOR_BRIDGE_SIM_TEST_UTIL_H_
#define LOCUS_TESTS_SENSOR_BRIDGE_SIM_TEST_UTIL_H_

// Helpers shared by the simulator tests.

#include <cmath>
#include <cstddef>
#include <optional>

#include "Eigen/Core"
#include "core/pose.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"

namespace locus::sim::testing {

// A robot state with a level body at `position_m` (world) and `yaw_rad`.
inline core::RobotState LevelRobotAt(const Eigen::Vector3d& position_m, double yaw_rad = 0.0) {
  core::RobotState robot;
  robot.body_in_world = core::PoseFromTranslationRpy(position_m, 0.0, 0.0, yaw_rad);
  return robot;
}

// Distance along origin + t dir to the plane z = gx x + gy y + z0, or nullopt
// when the ray is parallel to it or the plane lies behind the origin.
inline std::optional<double> RayPlaneDistance(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& dir, double gx, double gy,
                                              double z0) {
  const double denominator = dir.z() - gx * dir.x() - gy * dir.y();
  if (std::abs(denominator) < 1e-12) return std::nullopt;
  const double t = (gx * origin.x() + gy * origin.y() + z0 - origin.z()) / denominator;
  if (t < 0.0) return std::nullopt;
  return t;
}

// The world-frame ray of pixel (r, c) of a frame.
inline Eigen::Vector3d WorldRay(const core::RangeFrame& frame, int row, int col) {
  return (frame.sensor_in_world.linear() * frame.scanner.RayForPixel(row, col)).normalized();
}

inline std::size_t PixelIndex(const core::ScannerModel& scanner, int row, int col) {
  return static_cast<std::size_t>(row) * scanner.cols + col;
}

}  // namespace locus::sim::testing

#endif  // LOCUS_TESTS_SENSOR_BRIDGE_SIM_TEST_UTIL_H_
