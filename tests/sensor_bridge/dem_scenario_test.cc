// Elevation models for the dem: scenario (locus_sim_dem): .npy arrays and
// georeferenced GeoTIFFs read as grids, the declared rescale applied to the
// model's own pixel size, the walk's start west of the centre, and the
// ground's albedo, constant or from a raster, scaling the reflectance.

#include "sensor_bridge/sim/dem_scenario.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "gdal_priv.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/dem_terrain.h"
#include "sensor_bridge/sim/npy_grid.h"
#include "tests/support/status_matchers.h"
#include "tests/support/temp_path.h"

namespace locus::sim {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::locus::testing::TempPath;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A .npy file (format 1.0) with `descr`, `shape` and raw little-endian data.
std::string WriteNpy(const std::string& name, const std::string& dict_body,
                     const std::string& data) {
  std::string dict = "{" + dict_body + ", }";
  while ((10 + dict.size() + 1) % 64 != 0) dict += ' ';
  dict += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += '\x01';
  bytes += '\x00';
  bytes += static_cast<char>(dict.size() & 0xff);
  bytes += static_cast<char>(dict.size() >> 8);
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes << dict << data;
  return path;
}

template <typename T>
std::string Raw(const std::vector<T>& values) {
  std::string out(values.size() * sizeof(T), '\0');
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

TEST(NpyGrid, ReadsFloatAndIntegerArraysInCAndFortranOrder) {
  const std::string c_order =
      WriteNpy("c.npy", "'descr': '<f8', 'fortran_order': False, 'shape': (2, 3)",
               Raw<double>({1, 2, 3, 4, 5, 6.5}));
  absl::StatusOr<NpyGrid> grid = ReadNpyGrid(c_order);
  ASSERT_THAT(grid, IsOk());
  EXPECT_EQ(grid->rows, 2);
  EXPECT_EQ(grid->cols, 3);
  EXPECT_THAT(grid->values, ElementsAre(1, 2, 3, 4, 5, 6.5));
  // Fortran order stores columns first: the same 2 x 3 array.
  const std::string f_order =
      WriteNpy("f.npy", "'descr': '<i2', 'fortran_order': True, 'shape': (2, 3)",
               Raw<int16_t>({1, 4, 2, 5, -3, 6}));
  grid = ReadNpyGrid(f_order);
  ASSERT_THAT(grid, IsOk());
  EXPECT_THAT(grid->values, ElementsAre(1, 2, -3, 4, 5, 6));
  std::filesystem::remove(c_order);
  std::filesystem::remove(f_order);
}

TEST(NpyGrid, RefusesOtherDtypesRanksAndShortDataNamingTheFile) {
  const std::string big_endian = WriteNpy(
      "be.npy", "'descr': '>f4', 'fortran_order': False, 'shape': (2, 2)", std::string(16, '\0'));
  EXPECT_THAT(ReadNpyGrid(big_endian),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("descr '>f4'")));
  const std::string cube =
      WriteNpy("cube.npy", "'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 2)",
               std::string(32, '\0'));
  EXPECT_THAT(ReadNpyGrid(cube), StatusIs(absl::StatusCode::kInvalidArgument,
                                          HasSubstr(cube + ": .npy header: shape (2, 2, 2)")));
  const std::string shortened =
      WriteNpy("short.npy", "'descr': '<f4', 'fortran_order': False, 'shape': (2, 2)",
               std::string(15, '\0'));
  EXPECT_THAT(ReadNpyGrid(shortened),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("data cut short")));
  for (const std::string& path : {big_endian, cube, shortened}) std::filesystem::remove(path);
  EXPECT_THAT(ReadNpyGrid("/nonexistent.npy"), StatusIs(absl::StatusCode::kNotFound));
}

// A Float32 GeoTIFF with `pixel_m` square pixels (or the given transform).
std::string WriteGeoTiff(const std::string& name, int rows, int cols, const std::vector<float>& z,
                         const double transform[6], std::optional<double> no_data = std::nullopt) {
  GDALAllRegister();
  const std::string path = TempPath(name);
  GDALDataset* dataset = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
      path.c_str(), cols, rows, 1, GDT_Float32, nullptr);
  dataset->SetGeoTransform(const_cast<double*>(transform));
  if (no_data) dataset->GetRasterBand(1)->SetNoDataValue(*no_data);
  EXPECT_EQ(
      dataset->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, cols, rows, const_cast<float*>(z.data()),
                                          cols, rows, GDT_Float32, 0, 0),
      CE_None);
  GDALClose(GDALDataset::ToHandle(dataset));
  return path;
}

TEST(DemGrid, AGeoTiffDeclaresItsPixelSizeAndRefusesRotationAndNoData) {
  const double north_up[6] = {600000.0, 2.0, 0.0, 200000.0, 0.0, -2.0};
  const std::string path = WriteGeoTiff("two_m.tif", 2, 3, {1, 2, 3, 4, 5, 6}, north_up);
  absl::StatusOr<DemGrid> grid = ReadDemGrid(path);
  ASSERT_THAT(grid, IsOk());
  EXPECT_EQ(grid->pixel_size_m, 2.0);
  EXPECT_THAT(grid->values, ElementsAre(1, 2, 3, 4, 5, 6));
  const double rotated[6] = {600000.0, 2.0, 0.5, 200000.0, 0.5, -2.0};
  const std::string tilted = WriteGeoTiff("rotated.tif", 2, 3, {1, 2, 3, 4, 5, 6}, rotated);
  EXPECT_THAT(ReadDemGrid(tilted),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("rotated or its pixels")));
  const std::string holes =
      WriteGeoTiff("nodata.tif", 2, 3, {1, 2, -9999, 4, 5, 6}, north_up, -9999.0);
  EXPECT_THAT(ReadDemGrid(holes),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("sample at image row 0, col 2 is not finite (no-data)")));
  for (const std::string& p : {path, tilted, holes}) std::filesystem::remove(p);
}

TEST(DemScenario, ScalesTheModelsPixelSizeAndStartsWestOfItsCentre) {
  // 5 x 11 samples of 2 m: 20 m x 8 m, a plane rising 1 m per 2 m eastwards.
  std::vector<float> z;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 11; ++c) z.push_back(100.0f + c);
  }
  const double transform[6] = {0.0, 2.0, 0.0, 0.0, 0.0, -2.0};
  DemScenarioOptions options;
  options.path = WriteGeoTiff("plane.tif", 5, 11, z, transform);
  options.horizontal_scale = 0.5;
  options.vertical_scale = 0.25;
  absl::StatusOr<DemScenario> scenario = LoadDemScenario(options);
  std::filesystem::remove(options.path);
  ASSERT_THAT(scenario, IsOk());
  const HeightField& terrain = *scenario->terrain;
  EXPECT_DOUBLE_EQ(terrain.resolution_m(), 1.0);  // 2 m x 0.5
  // The centre 5 m east of the start (the origin), which is at height 0.
  EXPECT_DOUBLE_EQ(terrain.origin_m().x(), kDemStartWestOfCentreM - 5.0);
  EXPECT_NEAR(terrain.HeightAt(0.0, 0.0), 0.0, 1e-6);
  // 1 m per sample x 0.25 over 1 m of simulated ground.
  EXPECT_NEAR(terrain.HeightAt(3.0, 0.0) - terrain.HeightAt(2.0, 0.0), 0.25, 1e-6);
  EXPECT_FALSE(scenario->albedo);
}

TEST(DemScenario, AConstantAlbedoScalesTheReflectance) {
  std::vector<float> z(40 * 60, 0.0f);
  const double transform[6] = {0.0, 0.5, 0.0, 0.0, 0.0, -0.5};
  DemScenarioOptions options;
  options.path = WriteGeoTiff("flat.tif", 40, 60, z, transform);
  absl::StatusOr<DemScenario> bright = LoadDemScenario(options);
  options.albedo = 0.5;
  absl::StatusOr<DemScenario> dark = LoadDemScenario(options);
  ASSERT_THAT(bright, IsOk());
  ASSERT_THAT(dark, IsOk());
  const core::RangeFrame a = MakeDemWalk(*bright, 0.0, 1, "a").NextFrame();
  const core::RangeFrame b = MakeDemWalk(*dark, 0.0, 1, "b").NextFrame();
  int hits = 0;
  for (std::size_t i = 0; i < a.reflectance.size(); ++i) {
    if (a.reflectance[i] == 0) continue;
    ++hits;
    EXPECT_NEAR(b.reflectance[i], 0.5 * a.reflectance[i], 1.0) << "pixel " << i;
  }
  EXPECT_GT(hits, 1000);
  EXPECT_EQ(a.range_counts, b.range_counts);

  // An albedo raster must have the DEM's size.
  const double small[6] = {0.0, 0.5, 0.0, 0.0, 0.0, -0.5};
  options.albedo_path = WriteGeoTiff("albedo.tif", 4, 4, std::vector<float>(16, 0.3f), small);
  EXPECT_THAT(LoadDemScenario(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("--dem-reflectance: " + options.albedo_path +
                                 " is 4 x 4, the DEM 40 x 60")));
  std::filesystem::remove(options.albedo_path);
  options.albedo_path = WriteGeoTiff("albedo.tif", 40, 60, std::vector<float>(2400, 0.3f), small);
  absl::StatusOr<DemScenario> mapped = LoadDemScenario(options);
  ASSERT_THAT(mapped, IsOk());
  ASSERT_TRUE(mapped->albedo);
  EXPECT_NEAR(mapped->albedo(3.0, 1.0), 0.3, 1e-6);
  std::filesystem::remove(options.albedo_path);
  std::filesystem::remove(options.path);
}

}  // namespace
}  // namespace locus::sim
