// The obstacle course has the paper's features with the specified sizes:
// boulders 0.5-1.5 m tall (the largest 1.5 x 4 x 2 m), a 0.5 m deep, 1 m wide
// ditch with steep walls, a 30 degree ramp to 1 m ending in a drop, on
// rolling sand of about +-0.15 m.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/terrains.h"

namespace locus::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

class ObstacleCourseFeaturesTest : public ::testing::TestWithParam<uint64_t> {
 protected:
  ObstacleCourseLayout layout_ = MakeObstacleCourseLayout(GetParam());
  HeightField field_ = RenderObstacleCourse(layout_);
};

TEST_P(ObstacleCourseFeaturesTest, CoversTheCourseAtTwoCentimetres) {
  EXPECT_DOUBLE_EQ(field_.resolution_m(), 0.02);
  EXPECT_TRUE(field_.origin_m().isApprox(Eigen::Vector2d(-5.0, -15.0)));
  EXPECT_NEAR(field_.max_x_m(), 45.0, 1e-9);
  EXPECT_NEAR(field_.max_y_m(), 15.0, 1e-9);
  EXPECT_EQ(field_.samples(), MakeObstacleCourse(GetParam()).samples());
}

TEST_P(ObstacleCourseFeaturesTest, BouldersAreHalfAMetreToOneAndAHalfMetresTall) {
  int one_metre = 0, half_metre = 0, largest = 0;
  for (const Boulder& b : layout_.boulders) {
    SCOPED_TRACE(::testing::Message() << "boulder at " << b.center_m.transpose());
    EXPECT_GE(b.height_m, 0.5);
    EXPECT_LE(b.height_m, 1.5);
    EXPECT_GE(b.length_m, 1.0);
    EXPECT_LE(b.length_m, 4.0);
    // The rendered top stands height_m above the sand at its centre.
    const double sand = layout_.SandHeightAt(b.center_m.x(), b.center_m.y());
    EXPECT_NEAR(field_.HeightAt(b.center_m.x(), b.center_m.y()) - sand, b.height_m, 0.01);
    if (b.height_m >= 1.45) ++largest;
    if (std::abs(b.height_m - 1.0) < 0.05) ++one_metre;
    if (b.height_m <= 0.6) ++half_metre;
    if (b.height_m >= 1.45) {
      EXPECT_DOUBLE_EQ(b.length_m, 4.0);
      EXPECT_DOUBLE_EQ(b.width_m, 2.0);
    }
  }
  EXPECT_EQ(largest, 1);
  EXPECT_GE(one_metre, 3);
  EXPECT_GE(half_metre, 10);
}

TEST_P(ObstacleCourseFeaturesTest, BouldersHaveSteepSides) {
  for (const Boulder& b : layout_.boulders) {
    // Walk outwards along the long axis: somewhere near the rim the surface
    // is steeper than 60 degrees.
    const Eigen::Vector2d axis(std::cos(b.yaw_rad), std::sin(b.yaw_rad));
    double steepest = 0.0;
    for (double s = 0.8; s <= 1.0; s += 0.005) {
      const Eigen::Vector2d p = b.center_m + s * 0.5 * b.length_m * axis;
      steepest = std::max(steepest, field_.GradientAt(p.x(), p.y()).norm());
    }
    EXPECT_GT(steepest, std::tan(60.0 * kDegree)) << b.center_m.transpose();
  }
}

TEST_P(ObstacleCourseFeaturesTest, BouldersDoNotOverlap) {
  const auto& bs = layout_.boulders;
  for (std::size_t i = 0; i < bs.size(); ++i) {
    for (std::size_t j = i + 1; j < bs.size(); ++j) {
      EXPECT_GT((bs[i].center_m - bs[j].center_m).norm(),
                bs[i].FootprintRadiusM() + bs[j].FootprintRadiusM())
          << i << " " << j;
    }
  }
}

TEST_P(ObstacleCourseFeaturesTest, RampRisesAtThirtyDegreesToOneMetreThenDrops) {
  const Ramp& ramp = layout_.ramp;
  EXPECT_NEAR(ramp.slope_rad, 30.0 * kDegree, 1e-12);
  const double y = 0.5 * (ramp.min_y_m + ramp.max_y_m);
  const double mid_incline = 0.5 * (ramp.start_x_m + ramp.top_start_x_m());
  const double rise = field_.HeightAt(mid_incline + 0.2, y) - field_.HeightAt(mid_incline - 0.2, y);
  EXPECT_NEAR(std::atan(rise / 0.4), 30.0 * kDegree, 0.3 * kDegree);
  const double top_x = 0.5 * (ramp.top_start_x_m() + ramp.end_x_m());
  EXPECT_NEAR(field_.HeightAt(top_x, y) - ramp.base_z_m, 1.0, 0.005);
  // A vertical drop (within two grid cells) at the end, back to the sand.
  EXPECT_NEAR(field_.HeightAt(ramp.end_x_m() - 0.02, y) - ramp.base_z_m, 1.0, 0.005);
  EXPECT_NEAR(field_.HeightAt(ramp.end_x_m() + 0.02, y),
              layout_.SandHeightAt(ramp.end_x_m() + 0.02, y), 0.005);
  EXPECT_GT(ramp.max_y_m - ramp.min_y_m, 2.0);
}

TEST_P(ObstacleCourseFeaturesTest, DitchIsHalfAMetreDeepAndOneMetreWide) {
  const Ditch& d = layout_.ditch;
  EXPECT_DOUBLE_EQ(d.width_m, 1.0);
  for (double y = d.min_y_m + 0.5; y <= d.max_y_m - 0.5; y += 0.5) {
    const double x = d.center_x_m;
    EXPECT_NEAR(layout_.SandHeightAt(x, y) - field_.HeightAt(x, y), 0.5, 0.005) << y;
    // Full depth to within the walls' 5 cm run; ground level just outside.
    EXPECT_NEAR(layout_.SandHeightAt(x + 0.44, y) - field_.HeightAt(x + 0.44, y), 0.5, 0.005);
    EXPECT_NEAR(layout_.SandHeightAt(x - 0.56, y) - field_.HeightAt(x - 0.56, y), 0.0, 1e-3);
    // Against the neighbouring ground 1 m either side (the sand undulates).
    const double banks = 0.5 * (field_.HeightAt(x - 1.0, y) + field_.HeightAt(x + 1.0, y));
    EXPECT_NEAR(banks - field_.HeightAt(x, y), 0.5, 0.1) << y;
    // Steep walls: steeper than 80 degrees.
    EXPECT_GT(std::abs(field_.GradientAt(x + 0.475, y).x()), std::tan(80.0 * kDegree));
  }
}

TEST_P(ObstacleCourseFeaturesTest, SandRollsByAboutTenToTwentyCentimetres) {
  double lo = 1e9, hi = -1e9;
  for (double y = -15.0; y <= 15.0; y += 0.1) {
    for (double x = -5.0; x <= 45.0; x += 0.1) {
      const double z = layout_.SandHeightAt(x, y);
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  EXPECT_GT(0.5 * (hi - lo), 0.1);
  EXPECT_LT(0.5 * (hi - lo), 0.2);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ObstacleCourseFeaturesTest, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace locus::sim
