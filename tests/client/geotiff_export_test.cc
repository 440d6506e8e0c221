#include "client/geotiff_export.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "core/elevation_map.h"
#include "core/grid_geometry.h"
#include "core/pose.h"
#include "gdal_priv.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogr_spatialref.h"
#include "tests/support/geotiff_cells.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::ExpectEveryCellAtItsPlace;
using ::locus::testing::IsOk;
using ::locus::testing::OpenGeoTiff;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// Terrain known everywhere, so that a cell read back from the file can be
// checked against the place the file's georeferencing puts it.
double TerrainZ(double x_m, double y_m) { return 0.3 * x_m - 0.2 * y_m + 0.05 * x_m * y_m; }

// A map of TerrainZ over an off-origin grid, not square (so rows and columns
// cannot be swapped unnoticed), with all three labels: KNOWN where
// (row + col) % 3 == 0, OCCLUDED (upper bound 0.5 m above the terrain) where
// it is 1, UNKNOWN otherwise.
core::ElevationMap TerrainMap() {
  core::GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(-1.25, 2.5);
  grid.resolution_m = 0.25;
  grid.rows = 7;
  grid.cols = 5;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const std::size_t i = grid.Index(row, col);
      const Eigen::Vector2d centre = grid.CellCenter(row, col);
      const auto z = static_cast<float>(TerrainZ(centre.x(), centre.y()));
      if ((row + col) % 3 == 0) {
        map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
        map.elevation_m[i] = z;
        map.stddev_m[i] = 0.01f * static_cast<float>(1 + col);
      } else if ((row + col) % 3 == 1) {
        map.label[i] = static_cast<uint8_t>(core::CellLabel::kOccluded);
        map.upper_bound_m[i] = z + 0.5f;
      }
    }
  }
  map.CountLabels();
  map.stats.images_examined = 3;
  return map;
}

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(GeoTiffExportTest, EveryCellOfEveryLayerLiesWhereTheGeotransformPutsIt) {
  const core::ElevationMap map = TerrainMap();
  const std::string path = TempPath("local.tif");
  ASSERT_THAT(WriteElevationMapGeoTiff(map, /*map_in_world_frame=*/true, {}, path), IsOk());
  auto file = OpenGeoTiff(path);
  ASSERT_NE(file, nullptr);
  ExpectEveryCellAtItsPlace(*file, map, Eigen::Vector3d::Zero());
  EXPECT_STREQ(file->GetRasterBand(kGeoTiffElevationBand)->GetDescription(), "elevation_m");
  EXPECT_STREQ(file->GetRasterBand(kGeoTiffUpperBoundBand)->GetDescription(), "upper_bound_m");
  EXPECT_STREQ(file->GetRasterBand(kGeoTiffStddevBand)->GetDescription(), "stddev_m");
  EXPECT_THAT(file->GetRasterBand(kGeoTiffLabelBand)->GetDescription(), HasSubstr("2 KNOWN"));
  EXPECT_STREQ(file->GetRasterBand(kGeoTiffElevationBand)->GetUnitType(), "m");
  const OGRSpatialReference* srs = file->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  EXPECT_TRUE(srs->IsLocal());
  EXPECT_STREQ(file->GetMetadataItem("LOCUS_MAP_FRAME"), "WORLD");
  EXPECT_STREQ(file->GetMetadataItem("LOCUS_IMAGES_EXAMINED"), "3");
}

TEST(GeoTiffExportTest, AnEpsgPlacementShiftsByTheWorldOriginAndNamesTheSystem) {
  const core::ElevationMap map = TerrainMap();
  GeoTiffPlacement utm32n;
  utm32n.epsg = 32632;
  utm32n.world_origin_m = Eigen::Vector3d(465123.5, 5247321.25, 412.0);
  const std::string path = TempPath("utm.tif");
  ASSERT_THAT(WriteElevationMapGeoTiff(map, true, utm32n, path), IsOk());
  auto file = OpenGeoTiff(path);
  ASSERT_NE(file, nullptr);
  ExpectEveryCellAtItsPlace(*file, map, utm32n.world_origin_m);
  const OGRSpatialReference* srs = file->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  ASSERT_TRUE(srs->IsProjected());
  EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "32632");
}

TEST(GeoTiffExportTest, ABodyFrameMapIsWrittenInItsOwnFrameAndRefusedOnTheEarth) {
  const core::ElevationMap map = TerrainMap();
  const std::string path = TempPath("body.tif");
  ASSERT_THAT(WriteElevationMapGeoTiff(map, /*map_in_world_frame=*/false, {}, path), IsOk());
  auto file = OpenGeoTiff(path);
  ASSERT_NE(file, nullptr);
  EXPECT_STREQ(file->GetMetadataItem("LOCUS_MAP_FRAME"), "BODY");

  GeoTiffPlacement utm32n;
  utm32n.epsg = 32632;
  EXPECT_THAT(WriteElevationMapGeoTiff(map, false, utm32n, TempPath("body_utm.tif")),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("epsg: 32632")));
}

TEST(GeoTiffExportTest, UnknownAndNonMetricCodesAreRefusedNamingEpsg) {
  const core::ElevationMap map = TerrainMap();
  for (const int code : {999999, 4326 /* geographic, degrees */}) {
    GeoTiffPlacement placement;
    placement.epsg = code;
    EXPECT_THAT(WriteElevationMapGeoTiff(map, true, placement, TempPath("bad_epsg.tif")),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("epsg: ")))
        << code;
  }
}

TEST(GeoTiffExportTest, AnUnwritablePathIsAnErrorNamingThePath) {
  const std::string path = TempPath("no/such/dir/map.tif");
  EXPECT_THAT(WriteElevationMapGeoTiff(TerrainMap(), true, {}, path),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr(path)));
}

}  // namespace
}  // namespace locus::client
