#include "client/subimage_rendering.h"

#include <cmath>
#include <limits>
#include <vector>

#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

// A 40 x 60 rectangle at rows 100.., cols 50.. of a 256 x 256 image: range
// growing with the row (5 m .. 9 m), one no-return pixel, one edge row.
core::Subimage RectangleOfRanges(uint64_t frame_id) {
  core::Subimage s;
  s.source_id = "sim";
  s.frame_id = frame_id;
  s.rect = {100, 50, 40, 60};
  s.range_m = cv::Mat1f(40, 60);
  s.edges = cv::Mat1b(40, 60, uint8_t{0});
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 60; ++c) s.range_m(r, c) = 5.0f + 0.1f * r;
  }
  s.range_m(10, 10) = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < 60; ++c) s.edges(30, c) = 255;
  return s;
}

cv::Vec3b At(const RenderedSubimages& out, const SubimagePanel& panel, int row, int col) {
  return out.image.at<cv::Vec3b>(panel.image_area.y + row * panel.scale + panel.scale / 2,
                                 panel.image_area.x + col * panel.scale + panel.scale / 2);
}

TEST(SubimageRendering, EachPanelShowsTheWholeImageWithTheRectangleSentInIt) {
  auto rendered = RenderSubimages({RectangleOfRanges(7), RectangleOfRanges(6)});
  ASSERT_THAT(rendered, IsOk());
  ASSERT_EQ(rendered->panels.size(), 2u);
  const SubimagePanel& panel = rendered->panels[0];
  EXPECT_EQ(panel.frame_id, 7u);
  EXPECT_LT(panel.image_area.x, rendered->panels[1].image_area.x);  // newest left
  EXPECT_EQ(panel.image_area.width, 256 * panel.scale);
  // Not sent: dark grey; sent: a grey ramp, near light; no return black; edges white.
  EXPECT_EQ(At(*rendered, panel, 10, 10), kOutsideSubimageBgr);
  EXPECT_EQ(At(*rendered, panel, 200, 200), kOutsideSubimageBgr);
  const cv::Vec3b near = At(*rendered, panel, 100, 80);
  const cv::Vec3b far = At(*rendered, panel, 139, 80);
  EXPECT_EQ(near[0], near[1]);
  EXPECT_GT(near[0], far[0]);
  EXPECT_EQ(At(*rendered, panel, 110, 60), kInvalidRangeBgr);
  EXPECT_EQ(At(*rendered, panel, 130, 80), kRangeEdgeBgr);
  // The rectangle's outline, one pixel outside it.
  const cv::Point corner(panel.rectangle.x - 1, panel.rectangle.y - 1);
  EXPECT_EQ(rendered->image.at<cv::Vec3b>(corner), kSubimageFrameBgr);
  EXPECT_EQ(panel.rectangle.width, 60 * panel.scale);
  EXPECT_FLOAT_EQ(panel.min_range_m, 5.0f);
  EXPECT_NEAR(panel.max_range_m, 8.9f, 1e-5);
}

TEST(SubimageRendering, PanelsAreCappedAndNothingToDrawIsAnError) {
  auto one = RenderSubimages({RectangleOfRanges(3), RectangleOfRanges(2)}, 1);
  ASSERT_THAT(one, IsOk());
  EXPECT_EQ(one->panels.size(), 1u);
  EXPECT_THAT(RenderSubimages({}), StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(RenderSubimages({RectangleOfRanges(1)}, 0),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace locus::client
