// Leg layouts: the default hexapod and the layout file's syntax.

#include "client/planner/leg_layout.h"

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::planner {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(LegLayout, DefaultIsSixLegsFrontToRearLeftThenRight) {
  const std::vector<LegReach> legs = DefaultHexapodLegs();
  ASSERT_EQ(legs.size(), 6u);
  EXPECT_EQ(legs[0].name, "front_left");
  EXPECT_EQ(legs[5].name, "rear_right");
  EXPECT_EQ(legs[0].nominal_xy_m, Eigen::Vector2d(1.2, 1.0));
  EXPECT_EQ(legs[5].nominal_xy_m, Eigen::Vector2d(-1.2, -1.0));
  EXPECT_TRUE(legs[0].Contains(Eigen::Vector2d(1.94, 1.29)));
  EXPECT_FALSE(legs[0].Contains(Eigen::Vector2d(1.96, 1.0)));
  EXPECT_FALSE(legs[0].Contains(Eigen::Vector2d(1.2, 0.69)));
}

TEST(LegLayout, ParsesOneLegALineWithCommentsAndBlankLines) {
  auto legs = ParseLegLayout(
      "# a quadruped\n\nfl 1 0.8 0.5 0.2\nfr 1 -0.8 0.5 0.2  # right\n"
      "rl -1 0.8 0.5 0.2\n\trr\t-1 -0.8 0.5 0.2\r\n",
      "--legs_file");
  ASSERT_THAT(legs, IsOk());
  ASSERT_EQ(legs->size(), 4u);
  EXPECT_EQ((*legs)[1].name, "fr");
  EXPECT_EQ((*legs)[1].nominal_xy_m, Eigen::Vector2d(1.0, -0.8));
  EXPECT_EQ((*legs)[3].half_extent_m, Eigen::Vector2d(0.5, 0.2));
}

TEST(LegLayout, RefusesBadLinesNamingTheFieldAndTheLine) {
  EXPECT_THAT(ParseLegLayout("fl 1 0.8 0.5\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--legs_file: line 1")));
  EXPECT_THAT(ParseLegLayout("fl 1 0.8 0.5 0.2\nfr 1 x 0.5 0.2\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("line 2")));
  EXPECT_THAT(ParseLegLayout("fl 1 0.8 0 0.2\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("> 0")));
  EXPECT_THAT(ParseLegLayout("fl 1 0.8 0.5 0.2\nfl 1 -0.8 0.5 0.2\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("named twice")));
  EXPECT_THAT(ParseLegLayout("fl 1 nan 0.5 0.2\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("finite")));
  EXPECT_THAT(ParseLegLayout("# nothing\n", "--legs_file"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("no legs")));
  EXPECT_THAT(LoadLegLayoutFile("/nonexistent/legs.txt", "--legs_file"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr("--legs_file")));
}

}  // namespace
}  // namespace locus::planner
