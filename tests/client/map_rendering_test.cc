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
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr int kRows = 6;
constexpr int kCols = 8;

// Row 0: KNOWN, elevation 0.0 .. 0.7 m along x. Row 1: OCCLUDED. Row 2:
// UNKNOWN. Rows 3-5: KNOWN at 0.35 m, except (5, 7) OCCLUDED and (4, 0)
// UNKNOWN.
core::ElevationMap SyntheticMap() {
  core::GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(-0.4, -0.3);
  grid.resolution_m = 0.1;
  grid.rows = kRows;
  grid.cols = kCols;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  auto set_known = [&map](int r, int c, float z) {
    const std::size_t i = map.grid.Index(r, c);
    map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
    map.elevation_m[i] = z;
    map.stddev_m[i] = 0.01f;
  };
  auto set_occluded = [&map](int r, int c, float bound) {
    const std::size_t i = map.grid.Index(r, c);
    map.label[i] = static_cast<uint8_t>(core::CellLabel::kOccluded);
    map.upper_bound_m[i] = bound;
  };
  for (int c = 0; c < kCols; ++c) {
    set_known(0, c, 0.1f * c);
    set_occluded(1, c, 0.9f);
  }
  for (int r = 3; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) set_known(r, c, 0.35f);
  }
  set_occluded(5, 7, 1.2f);
  map.label[map.grid.Index(4, 0)] = static_cast<uint8_t>(core::CellLabel::kUnknown);
  map.elevation_m[map.grid.Index(4, 0)] = std::numeric_limits<float>::quiet_NaN();
  map.CountLabels();
  map.stats.images_examined = 4;
  map.stats.subimages_used = 3;
  map.stats.compute_ms = 12.5;
  return map;
}

cv::Vec3b Turbo(int index) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(index));
  cv::Mat colour;
  cv::applyColorMap(one, colour, cv::COLORMAP_TURBO);
  return colour.at<cv::Vec3b>(0, 0);
}

bool IsOccludedColour(const cv::Vec3b& pixel) {
  return pixel == kOccludedBgr || pixel == kOccludedHatchBgr;
}

cv::Vec3b At(const cv::Mat& image, cv::Point p) { return image.at<cv::Vec3b>(p); }

TEST(MapRendering, FlatColoursAreDistinctAndOutsideTheColourMap) {
  std::set<std::tuple<int, int, int>> colour_map;
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = Turbo(i);
    colour_map.emplace(c[0], c[1], c[2]);
  }
  for (const cv::Vec3b& flat : {kUnknownBgr, kOccludedBgr, kOccludedHatchBgr, kBackgroundBgr}) {
    EXPECT_EQ(colour_map.count({flat[0], flat[1], flat[2]}), 0u) << flat;
  }
  EXPECT_NE(kUnknownBgr, kOccludedBgr);
  EXPECT_NE(kUnknownBgr, kOccludedHatchBgr);
  EXPECT_NE(kUnknownBgr, kBackgroundBgr);
}

TEST(MapRendering, CellsHaveTheirLabelsColours) {
  const core::ElevationMap map = SyntheticMap();
  auto rendered = RenderElevationMap(map);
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
  // OCCLUDED: grey hatched in magenta; both show within a cell.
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
        grey += p == kOccludedBgr;
        magenta += p == kOccludedHatchBgr;
        EXPECT_TRUE(IsOccludedColour(p));
      }
    }
    EXPECT_GT(grey, 0);
    EXPECT_GT(magenta, 0);
  }
}

TEST(MapRendering, PlusYIsUpAndSmallMapsAreUpscaled) {
  auto rendered = RenderElevationMap(SyntheticMap());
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
      grey += p == kOccludedBgr;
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
  ASSERT_THAT(WriteElevationMapPng(map, path), IsOk());
  const cv::Mat read = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(read.empty());
  auto rendered = RenderElevationMap(map);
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
  EXPECT_THAT(
      WriteElevationMapJson(SyntheticMap(), v1::REFERENCE_FRAME_WORLD, "/nonexistent-dir/m.json"),
      StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("/nonexistent-dir")));
}

TEST(MapJson, HoldsGeometryLabelCountsAndStatistics) {
  const core::ElevationMap map = SyntheticMap();
  // 8 + 24 - 2 KNOWN, 8 + 1 OCCLUDED, 8 + 1 UNKNOWN.
  ASSERT_EQ(map.stats.cells_known, 30);
  const std::string json = ElevationMapToJson(map, v1::REFERENCE_FRAME_WORLD);
  EXPECT_THAT(json,
              HasSubstr("\"label_counts\": {\"unknown\": 9, \"occluded\": 9, \"known\": 30}"));
  EXPECT_THAT(json, HasSubstr("\"rows\": 6"));
  EXPECT_THAT(json, HasSubstr("\"cols\": 8"));
  EXPECT_THAT(json, HasSubstr("\"resolution_m\": 0.1"));
  EXPECT_THAT(json, HasSubstr("\"origin_m\": {\"x\": -0.4, \"y\": -0.3}"));
  EXPECT_THAT(json, HasSubstr("\"reference_frame\": \"REFERENCE_FRAME_WORLD\""));
  EXPECT_THAT(json, HasSubstr("\"rotation\": {\"w\": 1, \"x\": 0, \"y\": 0, \"z\": 0}"));
  EXPECT_THAT(json, HasSubstr("\"images_examined\": 4"));
  EXPECT_THAT(json, HasSubstr("\"subimages_used\": 3"));
  EXPECT_THAT(json, HasSubstr("\"cells_known\": 30"));
  EXPECT_THAT(json, HasSubstr("\"compute_ms\": 12.5"));
  EXPECT_THAT(json, HasSubstr("\"upper_bound_m\": {\"min\": 0.9"));
  EXPECT_THAT(json, ::testing::Not(HasSubstr("nan")));
  EXPECT_THAT(json, ::testing::Not(HasSubstr("inf")));
}

TEST(MapJson, EmptySummariesAreNull) {
  core::GridGeometry grid;
  grid.resolution_m = 0.5;
  grid.rows = 2;
  grid.cols = 2;
  const std::string json =
      ElevationMapToJson(core::ElevationMap::AllUnknown(grid, core::Pose3::Identity()),
                         v1::REFERENCE_FRAME_BODY_CURRENT);
  EXPECT_THAT(json, HasSubstr("\"elevation_m\": {\"min\": null, \"max\": null, \"mean\": null, "
                              "\"cells\": 0}"));
  EXPECT_THAT(json, HasSubstr("\"REFERENCE_FRAME_BODY_CURRENT\""));
}

TEST(MapJson, StringsAreEscaped) {
  EXPECT_EQ(JsonString("plain"), "\"plain\"");
  EXPECT_EQ(JsonString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(JsonString("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(JsonString(std::string("\x01", 1)), "\"\\u0001\"");
}

}  // namespace
}  // namespace locus::client
