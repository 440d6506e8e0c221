// The simulator's ground-truth visibility: a boulder on a plane hides the
// ground just behind it and nothing in front of or beside it; points off the
// image or out of range are out of view; and every surface point the
// simulated scanner hits is classified visible.

#include "sensor_bridge/sim/visibility.h"

#include <cmath>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/scanner_simulator.h"

namespace locus::sim {
namespace {

// z = 0 over x in [-5, 15], y in [-5, 5], with a 0.5 m box boulder at
// x in [3.0, 3.4], |y| <= 0.5.
HeightField BoulderOnPlane() {
  return HeightField::FromFunction(
      Eigen::Vector2d(-5.0, -5.0), 0.02, 501, 1001,
      [](double x, double y) { return (x >= 3.0 && x <= 3.4 && std::abs(y) <= 0.5) ? 0.5 : 0.0; });
}

// The default mount on a level body 2 m above the plane at the origin: the
// sensor at (0.5, 0, 3.5) pitched 55 degrees down, seeing the ground from
// about 0.7 m to 9 m ahead.
core::Pose3 SensorInWorld() {
  return core::PoseFromTranslationRpy(Eigen::Vector3d(0.0, 0.0, 2.0), 0.0, 0.0, 0.0) *
         DefaultSensorInBody();
}

class BoulderVisibility : public ::testing::Test {
 protected:
  HeightField terrain_ = BoulderOnPlane();
  ScannerSimOptions options_;
  VisibilityOracle oracle_{terrain_, options_.scanner, 40.0};
  core::Pose3 sensor_ = SensorInWorld();
};

TEST_F(BoulderVisibility, GroundInFrontOfTheBoulderIsVisible) {
  for (const double x : {1.5, 2.0, 2.9}) {
    EXPECT_EQ(oracle_.Classify(sensor_, x, 0.0), PointVisibility::kVisible) << "x = " << x;
  }
}

TEST_F(BoulderVisibility, BoulderTopIsVisible) {
  EXPECT_EQ(oracle_.Classify(sensor_, 3.2, 0.0), PointVisibility::kVisible);
}

TEST_F(BoulderVisibility, GroundInTheShadowBehindTheBoulderIsOccluded) {
  // The ray over the far top edge (3.4, 0.5) meets the ground at
  // x = 0.5 + 2.9 * 3.5 / 3.0 = 3.88.
  for (const double x : {3.45, 3.6, 3.8}) {
    EXPECT_EQ(oracle_.Classify(sensor_, x, 0.0), PointVisibility::kOccluded) << "x = " << x;
    EXPECT_FALSE(oracle_.IsVisible(sensor_, x, 0.0));
  }
}

TEST_F(BoulderVisibility, GroundBeyondTheShadowAndBesideTheBoulderIsVisible) {
  EXPECT_EQ(oracle_.Classify(sensor_, 4.0, 0.0), PointVisibility::kVisible);
  EXPECT_EQ(oracle_.Classify(sensor_, 6.0, 0.0), PointVisibility::kVisible);
  EXPECT_EQ(oracle_.Classify(sensor_, 3.6, 1.5), PointVisibility::kVisible);
}

TEST_F(BoulderVisibility, PointsOutsideTheImageOrRangeAreOutOfView) {
  EXPECT_EQ(oracle_.Classify(sensor_, -1.0, 0.0), PointVisibility::kOutOfView);  // behind
  EXPECT_EQ(oracle_.Classify(sensor_, 3.0, 4.5), PointVisibility::kOutOfView);   // far left
  EXPECT_EQ(oracle_.Classify(sensor_, 20.0, 0.0), PointVisibility::kOutOfView);  // off terrain
  const VisibilityOracle short_range(terrain_, options_.scanner, 5.0);
  EXPECT_EQ(short_range.Classify(sensor_, 2.0, 0.0), PointVisibility::kVisible);
  EXPECT_EQ(short_range.Classify(sensor_, 6.0, 0.0), PointVisibility::kOutOfView);
}

TEST_F(BoulderVisibility, EveryPointTheScannerHitsIsVisible) {
  const ScannerSimulator scanner(terrain_, options_, 1);
  const std::vector<float> ranges = scanner.TrueRangeImage(sensor_);
  int hits = 0, visible = 0;
  std::string examples;
  // Interior pixels: a border pixel's point projects onto the image edge, in or
  // out by rounding.
  for (int r = 1; r < options_.scanner.rows - 1; r += 3) {
    for (int c = 1; c < options_.scanner.cols - 1; c += 3) {
      const float range = ranges[static_cast<std::size_t>(r) * options_.scanner.cols + c];
      if (std::isnan(range)) continue;
      const Eigen::Vector3d p =
          sensor_.translation() + range * (sensor_.linear() * options_.scanner.RayForPixel(r, c));
      // The boulder's vertical faces: a hit there is not the surface point
      // above its (x, y), which is the top.
      if (std::abs(p.z() - terrain_.HeightAt(p.x(), p.y())) > 0.005) continue;
      ++hits;
      if (oracle_.IsVisible(sensor_, p.x(), p.y())) {
        ++visible;
      } else if (hits - visible <= 5) {
        examples += " (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                    std::to_string(p.z()) + ")";
      }
    }
  }
  ASSERT_GT(hits, 5000);
  EXPECT_GE(visible, 0.999 * hits)
      << visible << " of " << hits << " hit points visible; not:" << examples;
}

}  // namespace
}  // namespace locus::sim
