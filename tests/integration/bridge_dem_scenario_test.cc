// --scenario dem:FILE through the real programs: locus-bridge walks the
// simulator over an elevation model (../shared/data's Hinwil DEM when that
// folder is present, and a generated GeoTIFF) into locus-server; at noise 0
// every KNOWN cell of the map lies within 1 cm of the model's bilinear
// truth.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gdal_priv.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/dem_scenario.h"
#include "tests/integration/bridge_sources_fixture.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/terrain_truth.h"

namespace locus::testing {
namespace {

using ::testing::HasSubstr;

// Smooth hills, 1.5 m high, 0.5 m pixels over 60 m x 40 m, georeferenced
// (a geotransform: the model declares its pixel size), Float32.
std::string WriteHillsGeoTiff(const std::string& path) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) return "";
  const int cols = 121, rows = 81;
  GDALDataset* dataset = driver->Create(path.c_str(), cols, rows, 1, GDT_Float32, nullptr);
  if (dataset == nullptr) return "";
  double transform[6] = {2'700'000.0, 0.5, 0.0, 1'200'000.0, 0.0, -0.5};
  dataset->SetGeoTransform(transform);
  std::vector<float> z(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = 0.5 * c, y = 0.5 * r;
      z[static_cast<std::size_t>(r) * cols + c] =
          static_cast<float>(400.0 + 0.8 * std::sin(x / 6.0) * std::cos(y / 4.0) + 0.02 * x);
    }
  }
  const CPLErr written = dataset->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, cols, rows, z.data(),
                                                             cols, rows, GDT_Float32, 0, 0);
  GDALClose(GDALDataset::ToHandle(dataset));
  return written == CE_None ? path : "";
}

// Walks 4 steps over `dem` (noise 0) into a server, maps the ground ahead
// at 5 cm and scores every KNOWN cell against the model's bilinear truth.
void ExpectMapWithinACentimetreOfTheModel(BridgeSourcesTest& test, const std::string& server,
                                          const sim::DemScenarioOptions& dem,
                                          const std::string& scale) {
  std::printf("dem: scenario on %s, --dem-scale %s\n", dem.path.c_str(), scale.c_str());
  ASSERT_EQ(
      test.RunBridge(server, {"--source", "sim", "--scenario", "dem:" + dem.path, "--dem-scale",
                              scale, "--steps", "4", "--noise-m", "0", "--seed", "1"}),
      0);
  absl::StatusOr<core::ElevationMap> map =
      BridgeSourcesTest::MapOf(server, GroundAheadOfTheWalk(8.0));
  ASSERT_THAT(map, IsOk());
  absl::StatusOr<sim::DemScenario> truth = sim::LoadDemScenario(dem);
  ASSERT_THAT(truth, IsOk());
  // No cell is excluded: the models are smooth at this scale (no 1 km jumps).
  const KnownCellScore score = ScoreKnownCells(
      *map, [&truth](double x, double y) { return truth->terrain->HeightAt(x, y); }, 1000.0);
  std::printf("dem: %ld of %zu cells KNOWN, RMS %.2f mm, largest error %.2f mm\n",
              static_cast<long>(score.scored), map->grid.size(), 1e3 * score.rms_all_m,
              1e3 * score.max_abs_all_m);
  EXPECT_GT(score.scored, static_cast<int64_t>(map->grid.size() / 2));
  EXPECT_LE(score.max_abs_all_m, 0.01);
}

TEST_F(BridgeSourcesTest, DemScenarioOnTheHinwilModelMatchesItsBilinearTruthWithinACentimetre) {
  sim::DemScenarioOptions dem;
#ifdef LOCUS_SHARED_DATA_DIR
  dem.path = std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_hinwil_2m.tif";
#endif
  if (dem.path.empty() || !std::filesystem::exists(dem.path)) {
    GTEST_SKIP() << "../shared/data/dem/swiss_hinwil_2m.tif is not here";
  }
  // 2 m pixels read as 0.2 m, heights x 0.1 (the evaluation's rescale).
  dem.horizontal_scale = dem.vertical_scale = 0.1;
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  ExpectMapWithinACentimetreOfTheModel(*this, server, dem, "0.1");
  // The frames carry the default source id, named after the model.
  v1::MapRequest of_this_source = GroundAheadOfTheWalk(8.0);
  of_this_source.set_source_id("sim-dem-swiss_hinwil_2m-s1");
  absl::StatusOr<core::ElevationMap> map = MapOf(server, of_this_source);
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->stats.images_examined, 4);
}

TEST_F(BridgeSourcesTest, DemScenarioOnAGeneratedGeoTiffMatchesItsBilinearTruthWithinACentimetre) {
  sim::DemScenarioOptions dem;
  dem.path = WriteHillsGeoTiff(dir_ + "/hills.tif");
  ASSERT_FALSE(dem.path.empty());
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  ExpectMapWithinACentimetreOfTheModel(*this, server, dem, "1,1");
}

TEST_F(BridgeSourcesTest, DemScenarioFlagsAreCheckedNamingThem) {
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  EXPECT_EQ(RunBridge(server, {"--scenario", "dem:" + dir_ + "/missing.tif", "--steps", "1"}), 1);
  EXPECT_THAT(ReadFile(log_), HasSubstr("missing.tif: cannot be read as a raster"));
  const std::string hills = WriteHillsGeoTiff(dir_ + "/hills.tif");
  ASSERT_FALSE(hills.empty());
  EXPECT_EQ(RunBridge(server, {"--scenario", "dem:" + hills, "--dem-scale", "0,1", "--steps", "1"}),
            2);
  EXPECT_THAT(ReadFile(log_), HasSubstr("--dem-scale: scales must be finite and > 0"));
  EXPECT_EQ(
      RunBridge(server, {"--scenario", "dem:" + hills, "--dem-reflectance", "1.5", "--steps", "1"}),
      2);
  EXPECT_THAT(ReadFile(log_), HasSubstr("--dem-reflectance: an albedo in [0, 1]"));
}

}  // namespace
}  // namespace locus::testing
