// The default mount looks down in front of the robot: with the body 2 m
// above flat ground the image covers the ground from under 1 m to about 8 m
// ahead of the body origin.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;
using ::locus::sim::testing::PixelIndex;
using ::locus::sim::testing::WorldRay;

TEST(DefaultMountFootprintTest, SensorSitsOnTopPitchedDown55Degrees) {
  const core::Pose3 mount = DefaultSensorInBody();
  EXPECT_TRUE(mount.translation().isApprox(Eigen::Vector3d(0.5, 0.0, 1.5)));
  const Eigen::Vector3d boresight_body = mount.linear() * Eigen::Vector3d::UnitX();
  const double pitch = 55.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(boresight_body.isApprox(Eigen::Vector3d(std::cos(pitch), 0.0, -std::sin(pitch))));
  // Sensor y stays body y (left), sensor z tips forward.
  EXPECT_TRUE((mount.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitY()));
}

struct Footprint {
  double min_x = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_abs_y = 0.0;
  int hits = 0;
};

// Ground points of a frame in the body frame, optionally one column only.
Footprint BodyFootprint(double yaw_rad, int only_col = -1) {
  const HeightField ground = MakePlane(0.0, {-30.0, -30.0}, {30.0, 30.0}, 0.05);
  const ScannerSimulator sim(ground, ScannerSimOptions{}, 1);
  const core::RobotState robot = LevelRobotAt({3.0, -2.0, 2.0}, yaw_rad);
  const core::RangeFrame frame = sim.Acquire(robot, DefaultSensorInBody(), "t", 1, 0);
  const std::vector<float> range = sim.TrueRangeImage(frame.sensor_in_world);
  Footprint fp;
  for (int r = 0; r < frame.scanner.rows; ++r) {
    for (int c = 0; c < frame.scanner.cols; ++c) {
      if (only_col >= 0 && c != only_col) continue;
      const float t = range[PixelIndex(frame.scanner, r, c)];
      if (std::isnan(t)) continue;
      const Eigen::Vector3d p_world =
          frame.sensor_in_world.translation() + t * WorldRay(frame, r, c);
      const Eigen::Vector3d p_body = robot.body_in_world.inverse() * p_world;
      EXPECT_NEAR(p_world.z(), 0.0, 1e-4);
      fp.min_x = std::min(fp.min_x, p_body.x());
      fp.max_x = std::max(fp.max_x, p_body.x());
      fp.max_abs_y = std::max(fp.max_abs_y, std::abs(p_body.y()));
      ++fp.hits;
    }
  }
  return fp;
}

TEST(DefaultMountFootprintTest, FlatGroundFootprintSpansAboutOneToEightMetresAhead) {
  for (const double yaw : {0.0, 2.0}) {
    const Footprint fp = BodyFootprint(yaw);
    EXPECT_EQ(fp.hits, 256 * 256);  // every ray meets the ground
    EXPECT_GT(fp.min_x, 0.4);
    EXPECT_LT(fp.min_x, 1.0);
    EXPECT_GT(fp.max_x, 7.5);
    EXPECT_LT(fp.max_x, 10.0);
    EXPECT_GT(fp.max_abs_y, 3.5);  // the far corners, +-30 degrees of azimuth
    EXPECT_LT(fp.max_abs_y, 5.5);
  }
}

TEST(DefaultMountFootprintTest, CentreColumnSeesFromUnderOneToEightMetres) {
  const Footprint fp = BodyFootprint(0.0, 128);
  EXPECT_NEAR(fp.min_x, 0.5 + 3.5 / std::tan(85.0 * std::numbers::pi / 180.0), 0.05);
  EXPECT_NEAR(fp.max_x, 0.5 + 3.5 / std::tan(25.0 * std::numbers::pi / 180.0), 0.15);
  EXPECT_LT(fp.max_abs_y, 0.05);
}

}  // namespace
}  // namespace locus::sim
