// With no noise, every pixel's range is the analytic distance along its ray
// to a plane or a slope, within the 12-bit quantisation.

#include <cmath>
#include <numbers>
#include <optional>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;
using ::locus::sim::testing::PixelIndex;
using ::locus::sim::testing::RayPlaneDistance;
using ::locus::sim::testing::WorldRay;

constexpr double kDegree = std::numbers::pi / 180.0;

// Checks every pixel of a noiseless frame of `terrain`, the plane
// z = gx x + gy y + z0, seen from `robot`.
void ExpectAnalyticRanges(const HeightField& terrain, double gx, double gy, double z0,
                          const core::RobotState& robot) {
  const ScannerSimulator sim(terrain, ScannerSimOptions{}, 7);
  const core::RangeFrame frame = sim.Acquire(robot, DefaultSensorInBody(), "test", 1, 0);
  const std::vector<float> truth = sim.TrueRangeImage(frame.sensor_in_world);
  const Eigen::Vector3d origin = frame.sensor_in_world.translation();
  const double quantum = frame.conversion.scale_m_per_count;
  int hits = 0;
  for (int r = 0; r < frame.scanner.rows; ++r) {
    for (int c = 0; c < frame.scanner.cols; ++c) {
      const Eigen::Vector3d dir = WorldRay(frame, r, c);
      const std::optional<double> expected = RayPlaneDistance(origin, dir, gx, gy, z0);
      ASSERT_TRUE(expected.has_value());
      const std::size_t i = PixelIndex(frame.scanner, r, c);
      ASSERT_GT(frame.reflectance[i], 0) << r << "," << c;
      ++hits;
      EXPECT_NEAR(frame.conversion.MetresFromCounts(frame.range_counts[i]), *expected,
                  0.5 * quantum + 1e-4)
          << r << "," << c;
      EXPECT_NEAR(truth[i], *expected, 1e-4) << r << "," << c;
    }
  }
  EXPECT_EQ(hits, frame.scanner.rows * frame.scanner.cols);
}

TEST(RaycastAnalyticRangeTest, PlaneRangesMatchWithinQuantisation) {
  const HeightField plane = MakePlane(0.3, {-20.0, -20.0}, {30.0, 30.0}, 0.05);
  ExpectAnalyticRanges(plane, 0.0, 0.0, 0.3, LevelRobotAt({1.0, 2.0, 2.3}, 0.3));
}

TEST(RaycastAnalyticRangeTest, SlopeRangesMatchWithinQuantisation) {
  const double slope = 15.0 * kDegree, azimuth = 1.0;
  const HeightField tilted = MakeSlope(slope, azimuth, {-20.0, -20.0}, {30.0, 30.0}, 0.05);
  const double gx = -std::tan(slope) * std::cos(azimuth);
  const double gy = -std::tan(slope) * std::sin(azimuth);
  // Body 2 m above the slope, facing uphill and then across it.
  for (const double yaw : {azimuth + std::numbers::pi, azimuth + 0.5 * std::numbers::pi}) {
    const Eigen::Vector2d xy(0.5, -1.0);
    const double z = gx * xy.x() + gy * xy.y() + 2.0;
    ExpectAnalyticRanges(tilted, gx, gy, 0.0, LevelRobotAt({xy.x(), xy.y(), z}, yaw));
  }
}

}  // namespace
}  // namespace locus::sim
