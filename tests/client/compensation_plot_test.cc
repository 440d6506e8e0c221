#include "client/compensation_plot.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

// 40 steps: open loop for 20 with the error climbing to +20 cm, then closed
// loop, delta_z rising to meet it and the error falling back to zero.
v1::Compensation Walk() {
  v1::Compensation compensation;
  compensation.set_source_id("sim");
  for (int s = 1; s <= 40; ++s) {
    v1::CompensationStep* step = compensation.add_history();
    step->set_step(s);
    const bool closed = s > 20;
    step->set_closed_loop(closed);
    step->set_delta_z_m(closed ? 0.2 * (s - 20) / 20.0 : 0.0);
    step->set_error_m(closed ? 0.2 - step->delta_z_m() : 0.01 * s);
  }
  compensation.mutable_history(9)->set_error_m(NAN);  // a step without a map
  return compensation;
}

cv::Vec3b At(const CompensationPlot& plot, cv::Point p) { return plot.image.at<cv::Vec3b>(p); }

TEST(CompensationPlot, ErrorsAreDotsAndDeltaZALineOverTheClosedLoopShade) {
  absl::StatusOr<CompensationPlot> plot = RenderCompensationPlot(Walk(), 800, 400);
  ASSERT_THAT(plot, IsOk());
  EXPECT_EQ(plot->image.cols, 800);
  EXPECT_EQ(plot->image.rows, 400);
  EXPECT_EQ(plot->first_step, 1u);
  EXPECT_EQ(plot->last_step, 40u);
  EXPECT_LE(plot->min_m, 0.0);
  EXPECT_GE(plot->max_m, 0.2);
  // Error dots where the open-loop error climbs.
  EXPECT_EQ(At(*plot, plot->PointAt(15, 0.15)), kStepErrorBgr);
  // The correction's line where closed loop drives it up.
  EXPECT_EQ(At(*plot, plot->PointAt(35, 0.15)), kDeltaZBgr);
  // Shade under the closed-loop steps, white under the open-loop ones, a
  // grey line at zero; no dot for the step without a map.
  EXPECT_EQ(At(*plot, plot->PointAt(25, -0.04)), kClosedLoopShadeBgr);
  EXPECT_EQ(At(*plot, plot->PointAt(5, -0.04)), kPlotBackgroundBgr);
  EXPECT_EQ(At(*plot, plot->PointAt(30, 0.0)), kZeroLineBgr);
  EXPECT_EQ(At(*plot, plot->PointAt(10, 0.10)), kPlotBackgroundBgr);
  EXPECT_EQ(At(*plot, plot->PointAt(11, 0.11)), kStepErrorBgr);
}

TEST(CompensationPlot, AnEmptyHistoryIsRefused) {
  EXPECT_THAT(RenderCompensationPlot(v1::Compensation()),
              StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(RenderCompensationPlot(Walk(), 100, 50),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace locus::client
