#include "client/map_rendering.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <tuple>

#include "core/elevation_map.h"
#include "core/grid_geometry.h"
#include "core/pose.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tests/client/pixel_checks.h"
#include "tests/client/synthetic_map.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::client::testing::At;
using ::locus::client::testing::kCols;
using ::locus::client::testing::kRows;
using ::locus::client::testing::SyntheticMap;
using ::locus::client::testing::Turbo;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

bool IsOccludedGrey(const cv::Vec3b& pixel) {
  return pixel[0] == pixel[1] && pixel[1] == pixel[2] && pixel[0] >= kOccludedLowBgr[0] &&
         pixel[0] <= kOccludedHighBgr[0];
}

bool IsOccludedColour(const cv::Vec3b& pixel) {
  return IsOccludedGrey(pixel) || pixel == kOccludedHatchBgr;
}

// Colours exactly as the colour bar gives them.
RenderOptions Unshaded() {
  RenderOptions options;
  options.hill_shading = false;
  return options;
}

TEST(MapRendering, FlatColoursAreDistinctAndOutsideTheColourMap) {
  std::set<std::tuple<int, int, int>> colour_map;
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = Turbo(i);
    colour_map.emplace(c[0], c[1], c[2]);
  }
  for (int grey = kOccludedLowBgr[0]; grey <= kOccludedHighBgr[0]; ++grey) {
    EXPECT_EQ(colour_map.count({grey, grey, grey}), 0u) << grey;
  }
  for (const cv::Vec3b& flat : {kUnknownBgr, kOccludedHatchBgr, kBackgroundBgr}) {
    EXPECT_EQ(colour_map.count({flat[0], flat[1], flat[2]}), 0u) << flat;
  }
  EXPECT_FALSE(IsOccludedGrey(kUnknownBgr));
  EXPECT_NE(kUnknownBgr, kOccludedHatchBgr);
  EXPECT_NE(kUnknownBgr, kBackgroundBgr);
}

TEST(MapRendering, CellsHaveTheirLabelsColours) {
  const core::ElevationMap map = SyntheticMap();
  auto rendered = RenderElevationMap(map, Unshaded());
  ASSERT_THAT(rendered, IsOk());
  const cv::Mat& image = rendered->image;
  ASSERT_EQ(image.type(), CV_8UC3);
  EXPECT_TRUE(rendered->has_known);
  EXPECT_FLOAT_EQ(rendered->min_elevation_m, 0.0f);
  EXPECT_FLOAT_EQ(rendered->max_elevation_m, 0.7f);

  // KNOWN: the colour map scaled to the KNOWN cells' min..max.
  EXPECT_EQ(At(image, rendered->CellCenterPixel(0, 0)), Turbo(0));
  EXPECT_EQ(At(image, rendered->CellCenterPixel(0, 7)), Turbo(255));
  EXPECT_EQ(At(image, rendered->CellCenterPixel(3, 3)), Turbo(128));  // 0.35 of 0..0.7
  // UNKNOWN: black.
  for (int c = 0; c < kCols; ++c) {
    EXPECT_EQ(At(image, rendered->CellCenterPixel(2, c)), kUnknownBgr) << c;
  }
  EXPECT_EQ(At(image, rendered->CellCenterPixel(4, 0)), kUnknownBgr);
  // OCCLUDED: grey hatched in magenta; both show within a cell (away from
  // the region outline and ticks, which this map has none of).
  for (const auto& [r, c] : {std::pair{1, 0}, {1, 4}, {5, 7}}) {
    EXPECT_TRUE(IsOccludedColour(At(image, rendered->CellCenterPixel(r, c)))) << r << "," << c;
    const cv::Point centre = rendered->CellCenterPixel(r, c);
    const int half = rendered->cell_px / 2;
    cv::Mat cell =
        image(cv::Rect(centre.x - half, centre.y - half, rendered->cell_px, rendered->cell_px));
    int grey = 0, magenta = 0;
    for (int y = 0; y < cell.rows; ++y) {
      for (int x = 0; x < cell.cols; ++x) {
        const cv::Vec3b p = cell.at<cv::Vec3b>(y, x);
        grey += IsOccludedGrey(p);
        magenta += p == kOccludedHatchBgr;
        EXPECT_TRUE(IsOccludedColour(p));
      }
    }
    EXPECT_GT(grey, 0);
    EXPECT_GT(magenta, 0);
  }
}

TEST(MapRendering, PlusYIsUpAndSmallMapsAreUpscaled) {
  auto rendered = RenderElevationMap(SyntheticMap(), Unshaded());
  ASSERT_THAT(rendered, IsOk());
  EXPECT_GE(rendered->cell_px, 4);
  EXPECT_GE(std::max(rendered->map_area.width, rendered->map_area.height), 512);
  EXPECT_EQ(rendered->map_area.width, kCols * rendered->cell_px);
  EXPECT_EQ(rendered->map_area.height, kRows * rendered->cell_px);
  // Row 0 (minimum y) is the bottom row of the picture, col 0 the left.
  const cv::Point bottom_left(rendered->map_area.x + 1,
                              rendered->map_area.y + rendered->map_area.height - 2);
  EXPECT_EQ(At(rendered->image, bottom_left), Turbo(0));
  const cv::Point bottom_right(rendered->map_area.x + rendered->map_area.width - 2, bottom_left.y);
  EXPECT_EQ(At(rendered->image, bottom_right), Turbo(255));
  EXPECT_GT(rendered->CellCenterPixel(0, 0).y, rendered->CellCenterPixel(kRows - 1, 0).y);
  EXPECT_LT(rendered->CellCenterPixel(0, 0).x, rendered->CellCenterPixel(0, 1).x);
}

TEST(MapRendering, LegendHasTheColourBarTheSwatchesAndText) {
  auto rendered = RenderElevationMap(SyntheticMap());
  ASSERT_THAT(rendered, IsOk());
  const cv::Rect legend = rendered->legend_area;
  ASSERT_GT(legend.area(), 0);
  EXPECT_GE(legend.y, rendered->map_area.y + rendered->map_area.height);
  ASSERT_TRUE((legend & cv::Rect(0, 0, rendered->image.cols, rendered->image.rows)) == legend);
  const cv::Mat area = rendered->image(legend);
  std::set<std::tuple<int, int, int>> colours;
  int black = 0, grey = 0, magenta = 0, dark_text = 0;
  bool lowest = false, highest = false;
  const cv::Vec3b turbo_lowest = Turbo(0), turbo_highest = Turbo(255);
  for (int y = 0; y < area.rows; ++y) {
    for (int x = 0; x < area.cols; ++x) {
      const cv::Vec3b p = area.at<cv::Vec3b>(y, x);
      colours.emplace(p[0], p[1], p[2]);
      black += p == kUnknownBgr;
      grey += IsOccludedGrey(p);
      magenta += p == kOccludedHatchBgr;
      dark_text += p[0] == p[1] && p[1] == p[2] && p[0] > 0 && p[0] < 100;  // anti-aliased text
      lowest = lowest || p == turbo_lowest;
      highest = highest || p == turbo_highest;
    }
  }
  EXPECT_TRUE(lowest);  // the colour bar spans the whole colour map
  EXPECT_TRUE(highest);
  EXPECT_GT(colours.size(), 200u);
  EXPECT_GE(black, 10 * 10);  // the UNKNOWN swatch (and text)
  EXPECT_GT(grey, 0);         // the OCCLUDED swatch
  EXPECT_GT(magenta, 0);
  EXPECT_GT(dark_text, 0);
}

TEST(MapRendering, PngReadsBackWithTheSamePixels) {
  const core::ElevationMap map = SyntheticMap();
  const std::string path = ::testing::TempDir() + "/locus_map_rendering_test.png";
  ASSERT_THAT(WriteElevationMapPng(map, path, Unshaded()), IsOk());
  const cv::Mat read = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(read.empty());
  auto rendered = RenderElevationMap(map, Unshaded());
  ASSERT_THAT(rendered, IsOk());
  ASSERT_EQ(read.size(), rendered->image.size());
  EXPECT_EQ(cv::norm(read, rendered->image, cv::NORM_INF), 0.0);
  EXPECT_EQ(At(read, rendered->CellCenterPixel(0, 0)), Turbo(0));
  EXPECT_EQ(At(read, rendered->CellCenterPixel(2, 3)), kUnknownBgr);
  EXPECT_TRUE(IsOccludedColour(At(read, rendered->CellCenterPixel(1, 3))));
}

TEST(MapRendering, TitleAddsALegendLine) {
  RenderOptions options;
  options.title = "REFERENCE_FRAME_WORLD: 6 x 8 cells";
  auto titled = RenderElevationMap(SyntheticMap(), options);
  auto plain = RenderElevationMap(SyntheticMap());
  ASSERT_THAT(titled, IsOk());
  ASSERT_THAT(plain, IsOk());
  EXPECT_GT(titled->legend_area.height, plain->legend_area.height);
}

TEST(MapRendering, OneCellMapIsStillLargeAndAMapWithoutKnownCellsRenders) {
  core::GridGeometry grid;
  grid.resolution_m = 0.5;
  grid.rows = 1;
  grid.cols = 1;
  const core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  auto rendered = RenderElevationMap(map);
  ASSERT_THAT(rendered, IsOk());
  EXPECT_FALSE(rendered->has_known);
  EXPECT_GE(rendered->map_area.width, 512);
  EXPECT_EQ(At(rendered->image, rendered->CellCenterPixel(0, 0)), kUnknownBgr);
}

TEST(MapRendering, LargeMapsAreCappedAtOnePixelPerCell) {
  core::GridGeometry grid;
  grid.resolution_m = 0.01;
  grid.rows = 5000;
  grid.cols = 20;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  map.label[0] = static_cast<uint8_t>(core::CellLabel::kKnown);
  map.elevation_m[0] = 1.0f;
  auto rendered = RenderElevationMap(map);
  ASSERT_THAT(rendered, IsOk());
  EXPECT_EQ(rendered->cell_px, 1);
  EXPECT_EQ(rendered->map_area.height, 5000);
  EXPECT_EQ(At(rendered->image, rendered->CellCenterPixel(0, 0)), Turbo(128));  // min == max
}

TEST(MapRendering, RefusesEmptyOrInconsistentMaps) {
  core::ElevationMap empty;
  EXPECT_THAT(RenderElevationMap(empty), StatusIs(absl::StatusCode::kInvalidArgument));
  core::ElevationMap map = SyntheticMap();
  map.stddev_m.pop_back();
  EXPECT_THAT(RenderElevationMap(map),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("layer")));
}

TEST(MapRendering, UnwritablePathIsAFailedPreconditionNamingIt) {
  EXPECT_THAT(WriteElevationMapPng(SyntheticMap(), "/nonexistent-dir/x/map.png"),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("/nonexistent-dir/x")));
}

}  // namespace
}  // namespace locus::client
