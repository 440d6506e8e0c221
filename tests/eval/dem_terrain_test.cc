// Reading a real elevation model as simulator terrain: declared rescale,
// north-up orientation, re-centring on the start, and errors that name the
// file. (The swiss_hinwil test lives in dem_terrain_hinwil_test.cc, built
// only when ../shared/data exists.)

#include "sensor_bridge/sim/dem_terrain.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "tests/support/status_matchers.h"
#include "tests/support/temp_path.h"

namespace locus::sim {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::locus::testing::TempPath;
using ::testing::HasSubstr;

TEST(DemTerrain, RescalesFlipsNorthUpAndRecentresOnTheStart) {
  // 3 rows x 4 cols; image row 0 is north. Heights 100 + 10 * row + col.
  cv::Mat1f raster(3, 4);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) raster(r, c) = 100.0f + 10.0f * r + c;
  }
  const std::string path = TempPath("dem.tif");
  ASSERT_TRUE(cv::imwrite(path, raster));
  DemTerrainOptions options;
  options.pixel_size_m = 0.5;
  options.vertical_scale = 0.1;
  absl::StatusOr<HeightField> terrain = LoadDemTerrain(path, options);
  std::filesystem::remove(path);
  ASSERT_THAT(terrain, IsOk());
  EXPECT_EQ(terrain->rows(), 3);
  EXPECT_EQ(terrain->cols(), 4);
  EXPECT_DOUBLE_EQ(terrain->resolution_m(), 0.5);
  // Centred on the start (the origin): x in [-0.75, 0.75], y in [-0.5, 0.5].
  EXPECT_DOUBLE_EQ(terrain->origin_m().x(), -0.75);
  EXPECT_DOUBLE_EQ(terrain->origin_m().y(), -0.5);
  EXPECT_NEAR(terrain->HeightAt(0.0, 0.0), 0.0, 1e-6);
  // Height rises by 1 m per image row southwards (-y): 0.1 m per 0.5 m
  // sample after scaling; and by 0.1 m per column eastwards (+x).
  EXPECT_NEAR(terrain->HeightAt(-0.75, 0.5) - terrain->HeightAt(-0.75, -0.5), -2.0, 1e-5);
  EXPECT_NEAR(terrain->HeightAt(0.75, 0.5) - terrain->HeightAt(-0.75, 0.5), 0.3, 1e-5);
}

TEST(DemTerrain, CentreOffsetMovesTheRasterAwayFromTheStart) {
  cv::Mat1f raster(2, 2, 5.0f);
  const std::string path = TempPath("flat.tif");
  ASSERT_TRUE(cv::imwrite(path, raster));
  DemTerrainOptions options;
  options.pixel_size_m = 1.0;
  options.centre_offset_m = Eigen::Vector2d(10.0, -2.0);
  absl::StatusOr<HeightField> terrain = LoadDemTerrain(path, options);
  std::filesystem::remove(path);
  ASSERT_THAT(terrain, IsOk());
  EXPECT_DOUBLE_EQ(terrain->origin_m().x(), 9.5);
  EXPECT_DOUBLE_EQ(terrain->origin_m().y(), -2.5);
  EXPECT_NEAR(terrain->HeightAt(10.0, -2.0), 0.0, 1e-6);  // clamped, re-centred heights
}

TEST(DemTerrain, MissingFileIsNotFoundNamingTheFile) {
  EXPECT_THAT(LoadDemTerrain("/nonexistent/dem.tif"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr("/nonexistent/dem.tif")));
}

TEST(DemTerrain, NonFloatRasterIsRefusedNamingTheFile) {
  const std::string path = TempPath("gray.png");
  ASSERT_TRUE(cv::imwrite(path, cv::Mat1b(4, 4, uint8_t{7})));
  EXPECT_THAT(LoadDemTerrain(path), StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(path)));
  std::filesystem::remove(path);
}

TEST(DemTerrain, NoDataSampleIsRefused) {
  cv::Mat1f raster(3, 3, 1.0f);
  raster(1, 2) = std::nanf("");
  const std::string path = TempPath("nodata.tif");
  ASSERT_TRUE(cv::imwrite(path, raster));
  EXPECT_THAT(LoadDemTerrain(path),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("not finite")));
  std::filesystem::remove(path);
}

TEST(DemTerrain, BadRescaleIsRefused) {
  DemTerrainOptions options;
  options.pixel_size_m = 0.0;
  EXPECT_THAT(LoadDemTerrain("any.tif", options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("pixel_size_m")));
}

}  // namespace
}  // namespace locus::sim
