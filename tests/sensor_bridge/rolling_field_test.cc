// The rolling field: smooth hills about 1-2 m from peak to mean over 15-30 m,
// slopes up to about 15 degrees, on a 5 cm grid over the course's extent.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/terrains.h"

namespace locus::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

class RollingFieldTest : public ::testing::TestWithParam<uint64_t> {
 protected:
  HeightField field_ = MakeRollingField(GetParam());
};

TEST_P(RollingFieldTest, CoversTheExtentAtFiveCentimetres) {
  EXPECT_DOUBLE_EQ(field_.resolution_m(), 0.05);
  EXPECT_TRUE(field_.origin_m().isApprox(Eigen::Vector2d(-5.0, -15.0)));
  EXPECT_NEAR(field_.max_x_m(), 45.0, 1e-9);
  EXPECT_NEAR(field_.max_y_m(), 15.0, 1e-9);
}

TEST_P(RollingFieldTest, HillsRiseAboutOneToTwoMetres) {
  const double half_span = 0.5 * (field_.max_height_m() - field_.min_height_m());
  EXPECT_GT(half_span, 0.75);
  EXPECT_LT(half_span, 2.5);
}

TEST_P(RollingFieldTest, SlopesReachButDoNotExceedAboutFifteenDegrees) {
  double steepest = 0.0;
  for (int r = 0; r + 1 < field_.rows(); r += 3) {
    for (int c = 0; c + 1 < field_.cols(); c += 3) {
      const double x = field_.origin_m().x() + (c + 0.5) * field_.resolution_m();
      const double y = field_.origin_m().y() + (r + 0.5) * field_.resolution_m();
      steepest = std::max(steepest, field_.GradientAt(x, y).norm());
    }
  }
  EXPECT_GT(std::atan(steepest), 12.0 * kDegree);
  EXPECT_LT(std::atan(steepest), 16.0 * kDegree);
}

INSTANTIATE_TEST_SUITE_P(Seeds, RollingFieldTest, ::testing::Values(1, 2, 3, 4, 5));

}  // namespace
}  // namespace locus::sim
