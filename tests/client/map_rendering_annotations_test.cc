// What the console's pictures show besides the cells' colours: hill
// shading, a fixed colour range, OCCLUDED upper bounds, ticks in metres, a
// scale bar, the region and the robot, a caption that fits. Every check
// reads pixels of the rendered image.

#include <cmath>
#include <string>
#include <vector>

#include "client/map_rendering.h"
#include "core/elevation_map.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"
#include "tests/client/pixel_checks.h"
#include "tests/client/synthetic_map.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::client::testing::At;
using ::locus::client::testing::SyntheticMap;
using ::locus::client::testing::Turbo;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

bool IsDark(const cv::Vec3b& p) { return p[0] + p[1] + p[2] < 3 * 100; }
int Brightness(const cv::Vec3b& p) { return p[0] + p[1] + p[2]; }

// True when `value` is 1, 2 or 5 times a power of ten times an integer.
bool IsRoundMultiple(double value, double step) {
  const double k = value / step;
  return std::abs(k - std::round(k)) < 1e-6;
}

bool IsRoundStep(double step) {
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  return std::abs(mantissa - 1.0) < 1e-6 || std::abs(mantissa - 2.0) < 1e-6 ||
         std::abs(mantissa - 5.0) < 1e-6;
}

// 20 x 20 cells of 0.1 m: a ridge along y, rising towards +x up to col 9
// (facing west, towards the north-west light) and falling after it.
core::ElevationMap RidgeMap() {
  core::GridGeometry grid;
  grid.resolution_m = 0.1;
  grid.rows = 20;
  grid.cols = 20;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = grid.Index(r, c);
      map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
      map.elevation_m[i] = 0.05f * static_cast<float>(c <= 9 ? c : 19 - c);
    }
  }
  return map;
}

TEST(MapRenderingAnnotations, HillShadingLightsSlopesFacingTheLightAndLeavesFlatGroundAlone) {
  auto shaded = RenderElevationMap(RidgeMap());
  ASSERT_THAT(shaded, IsOk());
  // Cols 3 and 16 have the same elevation (0.15 m), so the same colour-bar
  // colour; the west-facing one is lit, the east-facing one in shade.
  for (int r = 2; r < 18; r += 5) {
    const cv::Vec3b lit = At(shaded->image, shaded->CellCenterPixel(r, 3));
    const cv::Vec3b dim = At(shaded->image, shaded->CellCenterPixel(r, 16));
    EXPECT_GT(Brightness(lit), Brightness(dim) + 60) << "row " << r;
  }
  core::ElevationMap flat = RidgeMap();
  for (float& z : flat.elevation_m) z = 0.2f;
  auto flat_shaded = RenderElevationMap(flat);
  ASSERT_THAT(flat_shaded, IsOk());
  EXPECT_EQ(At(flat_shaded->image, flat_shaded->CellCenterPixel(10, 10)), Turbo(128));
}

TEST(MapRenderingAnnotations, AFixedColourRangeGivesOneColourPerElevationAcrossMaps) {
  RenderOptions fixed;
  fixed.hill_shading = false;
  fixed.min_elevation_m = 0.0f;
  fixed.max_elevation_m = 1.0f;
  core::ElevationMap steeper = SyntheticMap();
  for (int c = 0; c < testing::kCols; ++c) steeper.elevation_m[steeper.grid.Index(0, c)] *= 2.0f;
  auto a = RenderElevationMap(SyntheticMap(), fixed);
  auto b = RenderElevationMap(steeper, fixed);
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  // 0.35 m of 0..1 m in both; 1.4 m is beyond the range and takes its end.
  EXPECT_EQ(At(a->image, a->CellCenterPixel(3, 3)), Turbo(89));
  EXPECT_EQ(At(b->image, b->CellCenterPixel(3, 3)), Turbo(89));
  EXPECT_EQ(At(b->image, b->CellCenterPixel(0, 7)), Turbo(255));
  EXPECT_FLOAT_EQ(b->max_elevation_m, 1.0f);
  // Without it each map scales to its own extremes: the colours differ.
  RenderOptions own;
  own.hill_shading = false;
  auto own_a = RenderElevationMap(SyntheticMap(), own);
  auto own_b = RenderElevationMap(steeper, own);
  EXPECT_NE(At(own_a->image, own_a->CellCenterPixel(3, 3)),
            At(own_b->image, own_b->CellCenterPixel(3, 3)));

  fixed.min_elevation_m = 1.0f;
  EXPECT_THAT(RenderElevationMap(SyntheticMap(), fixed),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

// The brightest non-hatch pixel of a cell.
cv::Vec3b CellGrey(const RenderedMap& rendered, int row, int col) {
  const cv::Point centre = rendered.CellCenterPixel(row, col);
  cv::Vec3b grey(0, 0, 0);
  for (int dy = -rendered.cell_px / 4; dy <= rendered.cell_px / 4; ++dy) {
    for (int dx = -rendered.cell_px / 4; dx <= rendered.cell_px / 4; ++dx) {
      const cv::Vec3b p = At(rendered.image, centre + cv::Point(dx, dy));
      if (p != kOccludedHatchBgr && Brightness(p) > Brightness(grey)) grey = p;
    }
  }
  return grey;
}

TEST(MapRenderingAnnotations, OccludedCellsShowTheirUpperBoundAsAGreyUnderTheHatching) {
  RenderOptions options;
  options.min_elevation_m = 0.0f;
  options.max_elevation_m = 1.2f;
  auto rendered = RenderElevationMap(SyntheticMap(), options);
  ASSERT_THAT(rendered, IsOk());
  const cv::Vec3b at_0_9 = CellGrey(*rendered, 1, 0);  // bound 0.9 m
  const cv::Vec3b at_1_2 = CellGrey(*rendered, 5, 7);  // bound 1.2 m, the top of the range
  EXPECT_EQ(at_1_2, kOccludedHighBgr);
  EXPECT_EQ(at_0_9[0], at_0_9[1]);
  EXPECT_EQ(at_0_9[1], at_0_9[2]);
  EXPECT_GT(at_0_9[0], kOccludedLowBgr[0]);
  EXPECT_LT(at_0_9[0], kOccludedHighBgr[0]);
}

TEST(MapRenderingAnnotations, AxisTicksAreRoundMetresDrawnWhereThoseCoordinatesAre) {
  const core::ElevationMap map = SyntheticMap();
  auto rendered = RenderElevationMap(map);
  ASSERT_THAT(rendered, IsOk());
  ASSERT_GE(rendered->x_ticks.size(), 3u);
  ASSERT_GE(rendered->y_ticks.size(), 3u);
  const double x_step = rendered->x_ticks[1].value - rendered->x_ticks[0].value;
  const double y_step = rendered->y_ticks[1].value - rendered->y_ticks[0].value;
  EXPECT_TRUE(IsRoundStep(x_step)) << x_step;
  EXPECT_TRUE(IsRoundStep(y_step)) << y_step;
  const cv::Rect& area = rendered->map_area;
  for (const Tick& tick : rendered->x_ticks) {
    EXPECT_TRUE(IsRoundMultiple(tick.value, x_step)) << tick.value;
    EXPECT_GE(tick.value, map.grid.origin_m.x() - 1e-9);
    EXPECT_EQ(tick.pixel, rendered->MapPointPixel(map.grid, Eigen::Vector2d(tick.value, 0.0)).x);
    EXPECT_TRUE(IsDark(At(rendered->image, cv::Point(tick.pixel, area.br().y + 3))))
        << "tick mark at x = " << tick.value;
  }
  for (const Tick& tick : rendered->y_ticks) {
    EXPECT_TRUE(IsRoundMultiple(tick.value, y_step)) << tick.value;
    EXPECT_EQ(tick.pixel, rendered->MapPointPixel(map.grid, Eigen::Vector2d(0.0, tick.value)).y);
    EXPECT_TRUE(IsDark(At(rendered->image, cv::Point(area.x - 3, tick.pixel))))
        << "tick mark at y = " << tick.value;
  }
  // +y up: larger y higher in the picture.
  EXPECT_LT(rendered->y_ticks.back().pixel, rendered->y_ticks.front().pixel);
}

TEST(MapRenderingAnnotations, ColourBarTicksSitUnderTheirColours) {
  auto rendered = RenderElevationMap(SyntheticMap());  // 0 .. 0.7 m
  ASSERT_THAT(rendered, IsOk());
  ASSERT_GE(rendered->bar_ticks.size(), 3u);
  const cv::Rect& bar = rendered->colour_bar;
  for (const Tick& tick : rendered->bar_ticks) {
    EXPECT_GE(tick.value, 0.0);
    EXPECT_LE(tick.value, 0.7 + 1e-6);
    EXPECT_TRUE(IsDark(At(rendered->image, cv::Point(tick.pixel, bar.br().y + 2))));
    // The bar's colour above the tick is the colour of that elevation.
    const int index = static_cast<int>(std::lround(tick.value / 0.7 * 255.0));
    const cv::Vec3b above = At(rendered->image, cv::Point(tick.pixel, bar.y + bar.height / 2));
    bool near = false;
    for (int d = -2; d <= 2; ++d) near = near || above == Turbo(std::clamp(index + d, 0, 255));
    EXPECT_TRUE(near) << "tick " << tick.value << " over " << above;
  }
}

TEST(MapRenderingAnnotations, TheScaleBarIsARoundLengthAtTheMapsScale) {
  const core::ElevationMap map = SyntheticMap();
  auto rendered = RenderElevationMap(map);
  ASSERT_THAT(rendered, IsOk());
  EXPECT_TRUE(IsRoundStep(rendered->scale_bar_m)) << rendered->scale_bar_m;
  const double px_per_m = rendered->cell_px / map.grid.resolution_m;
  EXPECT_EQ(rendered->scale_bar.width, std::lround(rendered->scale_bar_m * px_per_m));
  EXPECT_GE(rendered->scale_bar.width, 60);
  EXPECT_LE(rendered->scale_bar.width, 200);
  const cv::Rect& s = rendered->scale_bar;
  EXPECT_TRUE(IsDark(At(rendered->image, cv::Point(s.x + 1, s.y + s.height / 2))));
  EXPECT_TRUE(IsDark(At(rendered->image, cv::Point(s.br().x - 2, s.y + s.height / 2))));
  EXPECT_FALSE(IsDark(At(rendered->image, cv::Point(s.br().x + 2, s.y - 3))));
}

TEST(MapRenderingAnnotations, TheRegionAndTheRobotAreDrawnWhereTheyAre) {
  const core::ElevationMap map = SyntheticMap();
  RenderOptions options;
  options.region_m = {{-0.2, -0.2}, {0.2, -0.2}, {0.2, 0.2}, {-0.2, 0.2}};
  options.robot = MapPose2{0.1, 0.0, M_PI / 2};  // heading +y: up in the picture
  auto rendered = RenderElevationMap(map, options);
  auto plain = RenderElevationMap(map);
  ASSERT_THAT(rendered, IsOk());
  ASSERT_THAT(plain, IsOk());
  for (const Eigen::Vector2d& midpoint :
       std::vector<Eigen::Vector2d>{{0.0, -0.2}, {0.2, 0.05}, {0.05, 0.2}, {-0.2, -0.05}}) {
    const cv::Point p = rendered->MapPointPixel(map.grid, midpoint);
    EXPECT_EQ(At(rendered->image, p), kOutlineDarkBgr) << midpoint.transpose();
  }
  const cv::Point robot = rendered->MapPointPixel(map.grid, Eigen::Vector2d(0.1, 0.0));
  EXPECT_EQ(At(rendered->image, robot), kOutlineLightBgr);
  EXPECT_EQ(At(rendered->image, robot + cv::Point(0, -9)), kOutlineLightBgr);  // the nose, up
  EXPECT_EQ(At(rendered->image, robot + cv::Point(0, 9)),
            At(plain->image, robot + cv::Point(0, 9)));  // behind the tail: the cell
}

// Dark pixels of the caption's rows outside its area.
int CaptionOverflow(const RenderedMap& rendered) {
  int outside = 0;
  const cv::Rect& caption = rendered.caption_area;
  for (int y = caption.y; y < caption.br().y; ++y) {
    for (int x = 0; x < rendered.image.cols; ++x) {
      if (!caption.contains(cv::Point(x, y)) && IsDark(rendered.image.at<cv::Vec3b>(y, x))) {
        ++outside;
      }
    }
  }
  return outside;
}

TEST(MapRenderingAnnotations, ACaptionWrapsToFitTheSmallestMap) {
  core::GridGeometry grid;
  grid.resolution_m = 0.05;
  grid.rows = 1;
  grid.cols = 1;
  RenderOptions options;
  options.title =
      "REFERENCE_FRAME_BODY_AT: 1 x 1 cells of 0.05 m, 12 images examined, 3 skipped, 2 used, "
      "compute 0.4 ms, policy NEWEST, source rover-7-front-scanner, polygon 4 vertices, band "
      "unset, a caption long enough to need three lines at the narrowest picture";
  auto rendered =
      RenderElevationMap(core::ElevationMap::AllUnknown(grid, core::Pose3::Identity()), options);
  ASSERT_THAT(rendered, IsOk());
  const cv::Rect image(0, 0, rendered->image.cols, rendered->image.rows);
  ASSERT_EQ(rendered->caption_area & image, rendered->caption_area);
  EXPECT_GE(rendered->caption_area.height, 3 * 18);
  EXPECT_EQ(CaptionOverflow(*rendered), 0);
  int dark_in_last_line = 0;
  for (int y = rendered->caption_area.br().y - 18; y < rendered->caption_area.br().y; ++y) {
    for (int x = rendered->caption_area.x; x < rendered->caption_area.br().x; ++x) {
      dark_in_last_line += IsDark(rendered->image.at<cv::Vec3b>(y, x));
    }
  }
  EXPECT_GT(dark_in_last_line, 0);
}

}  // namespace
}  // namespace locus::client
