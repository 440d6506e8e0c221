// The truth check of footholds on the obstacle course flags what it is
// meant to: feet on the ditch's walls and on a boulder's edge, and steep
// ground; flat sand passes.

#include "tests/client/planner/foothold_truth.h"

#include <numbers>

#include "gtest/gtest.h"

namespace locus::planner::testing {
namespace {

class FootholdTruth : public ::testing::Test {
 protected:
  FootholdTruth()
      : layout_(sim::MakeObstacleCourseLayout(1)), terrain_(sim::RenderObstacleCourse(layout_)) {}
  FootTruth At(double x, double y) {
    return MeasureFootTruth(layout_, terrain_, Eigen::Vector2d(x, y), 0.15);
  }
  sim::ObstacleCourseLayout layout_;
  sim::HeightField terrain_;
};

TEST_F(FootholdTruth, FlatSandPasses) {
  const FootTruth truth = At(3.0, 0.0);
  EXPECT_FALSE(truth.on_ditch_wall);
  EXPECT_FALSE(truth.on_boulder_edge);
  EXPECT_LT(truth.slope_rad, 10.0 * std::numbers::pi / 180.0);
  EXPECT_NEAR(truth.height_m, layout_.SandHeightAt(3.0, 0.0), 0.01);
}

TEST_F(FootholdTruth, FlagsAFootOverTheDitchsRimOrWall) {
  const sim::Ditch& ditch = layout_.ditch;
  const double rim = ditch.center_x_m - 0.5 * ditch.width_m;
  EXPECT_TRUE(At(rim, 0.0).on_ditch_wall);
  EXPECT_TRUE(At(rim + 0.1, 1.0).on_ditch_wall);          // the foot's back over the sand
  EXPECT_FALSE(At(rim - 0.16, 1.0).on_ditch_wall);        // all on the sand before it
  EXPECT_FALSE(At(ditch.center_x_m, 1.0).on_ditch_wall);  // all on the floor
  EXPECT_GT(At(rim, 0.0).height_range_m, 0.4);
}

TEST_F(FootholdTruth, FlagsAFootOverABouldersEdgeButNotOnItsTop) {
  const sim::Boulder& boulder = layout_.boulders[2];  // the 1.5 m one at x = 12
  EXPECT_FALSE(At(boulder.center_m.x(), boulder.center_m.y()).on_boulder_edge);
  // Its short axis is almost y: the rim lies about width / 2 from the centre.
  const double rim_y = boulder.center_m.y() - 0.5 * boulder.width_m;
  EXPECT_TRUE(At(boulder.center_m.x(), rim_y).on_boulder_edge);
  EXPECT_FALSE(At(boulder.center_m.x(), rim_y - 0.3).on_boulder_edge);
}

TEST_F(FootholdTruth, MeasuresTheRampsSlope) {
  const sim::Ramp& ramp = layout_.ramp;
  const FootTruth truth = At(ramp.start_x_m + 0.8, 0.5 * (ramp.min_y_m + ramp.max_y_m));
  EXPECT_NEAR(truth.slope_rad, ramp.slope_rad, 0.01);
}

}  // namespace
}  // namespace locus::planner::testing
