#include "client/geotiff_export.h"

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cpl_conv.h"
#include "cpl_error.h"
#include "cpl_string.h"
#include "gdal_priv.h"
#include "ogr_spatialref.h"

namespace locus::client {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(GDALDataset::ToHandle(dataset)); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// GDAL reports errors through a thread-local "last error"; the quiet handler
// keeps them off stderr so that they reach the caller once, in the status.
class QuietGdalErrors {
 public:
  QuietGdalErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;

  static std::string LastMessage() {
    const char* message = CPLGetLastErrorMsg();
    return message != nullptr && *message != '\0' ? message : "no reason given by GDAL";
  }
};

absl::Status PathError(const std::string& path, const std::string& what) {
  return absl::FailedPreconditionError(
      absl::StrCat("path \"", path, "\": ", what, ": ", QuietGdalErrors::LastMessage()));
}

absl::StatusOr<OGRSpatialReference> CoordinateSystem(bool map_in_world_frame,
                                                     const GeoTiffPlacement& placement) {
  OGRSpatialReference srs;
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (placement.epsg == 0) {
    srs.SetLocalCS(map_in_world_frame ? "Locus world frame" : "Locus body frame");
    srs.SetLinearUnits(SRS_UL_METER, 1.0);
    return srs;
  }
  if (!map_in_world_frame) {
    return absl::InvalidArgumentError(absl::StrCat(
        "epsg: ", placement.epsg,
        " places the map on the Earth, which needs a world-frame map (this one is in the body "
        "frame)"));
  }
  if (srs.importFromEPSG(placement.epsg) != OGRERR_NONE) {
    return absl::InvalidArgumentError(absl::StrCat(
        "epsg: ", placement.epsg, " is not a known EPSG code: ", QuietGdalErrors::LastMessage()));
  }
  if (!srs.IsProjected() || std::abs(srs.GetLinearUnits() - 1.0) > 1e-12) {
    return absl::InvalidArgumentError(absl::StrCat(
        "epsg: ", placement.epsg, " (", srs.GetName(),
        ") is not a projected coordinate system in metres (east, north), as the map's grid is"));
  }
  return srs;
}

// The layer's rows from the top (maximum y) down, as GDAL stores them.
std::vector<float> NorthUpRows(const core::GridGeometry& grid, const std::vector<float>& layer,
                               float offset) {
  std::vector<float> rows(grid.size());
  for (int row = 0; row < grid.rows; ++row) {
    const int file_row = grid.rows - 1 - row;
    for (int col = 0; col < grid.cols; ++col) {
      rows[static_cast<std::size_t>(file_row) * grid.cols + col] =
          layer[grid.Index(row, col)] + offset;
    }
  }
  return rows;
}

std::vector<float> LabelsAsFloat(const std::vector<uint8_t>& label) {
  return std::vector<float>(label.begin(), label.end());
}

void SetMapMetadata(const core::ElevationMap& map, bool map_in_world_frame, GDALDataset& dataset) {
  const Eigen::Vector3d t = map.map_in_world.translation();
  const Eigen::Quaterniond q(map.map_in_world.rotation());
  const std::array<std::pair<const char*, std::string>, 8> items = {{
      {"LOCUS_MAP_FRAME", map_in_world_frame ? "WORLD" : "BODY"},
      {"LOCUS_RESOLUTION_M", absl::StrFormat("%.17g", map.grid.resolution_m)},
      {"LOCUS_MAP_IN_WORLD_TRANSLATION_M",
       absl::StrFormat("%.17g %.17g %.17g", t.x(), t.y(), t.z())},
      {"LOCUS_MAP_IN_WORLD_QUATERNION_WXYZ",
       absl::StrFormat("%.17g %.17g %.17g %.17g", q.w(), q.x(), q.y(), q.z())},
      {"LOCUS_IMAGES_EXAMINED", absl::StrCat(map.stats.images_examined)},
      {"LOCUS_IMAGES_SKIPPED", absl::StrCat(map.stats.images_skipped)},
      {"LOCUS_SUBIMAGES_USED", absl::StrCat(map.stats.subimages_used)},
      {"LOCUS_CELLS_KNOWN_OCCLUDED_UNKNOWN",
       absl::StrCat(map.stats.cells_known, " ", map.stats.cells_occluded, " ",
                    map.stats.cells_unknown)},
  }};
  for (const auto& [key, value] : items) dataset.SetMetadataItem(key, value.c_str());
}

struct BandContent {
  int band;
  const char* description;
  const char* unit;
  std::vector<float> north_up;
};

absl::Status WriteBand(const core::GridGeometry& grid, const BandContent& content,
                       const std::string& path, GDALDataset& dataset) {
  GDALRasterBand* band = dataset.GetRasterBand(content.band);
  band->SetDescription(content.description);
  band->SetUnitType(content.unit);
  band->SetNoDataValue(std::numeric_limits<double>::quiet_NaN());
  if (band->RasterIO(GF_Write, 0, 0, grid.cols, grid.rows,
                     const_cast<float*>(content.north_up.data()), grid.cols, grid.rows, GDT_Float32,
                     0, 0) != CE_None) {
    return PathError(path, absl::StrCat("writing band ", content.band));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteElevationMapGeoTiff(const core::ElevationMap& map, bool map_in_world_frame,
                                      const GeoTiffPlacement& placement, const std::string& path) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  QuietGdalErrors quiet;
  absl::StatusOr<OGRSpatialReference> srs = CoordinateSystem(map_in_world_frame, placement);
  if (!srs.ok()) return srs.status();
  const core::GridGeometry& grid = map.grid;
  if (grid.rows <= 0 || grid.cols <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("map: an empty grid (", grid.rows, " x ", grid.cols, " cells) has no raster"));
  }
  for (const std::size_t layer_size :
       {map.elevation_m.size(), map.upper_bound_m.size(), map.stddev_m.size(), map.label.size()}) {
    if (layer_size != grid.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("map: a layer of ", layer_size, " cells on a grid of ", grid.size()));
    }
  }

  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) return absl::InternalError("GDAL has no GTiff driver");
  CPLStringList creation;
  creation.SetNameValue("COMPRESS", "DEFLATE");
  creation.SetNameValue("PREDICTOR", "3");  // floating-point predictor
  DatasetPtr dataset(
      driver->Create(path.c_str(), grid.cols, grid.rows, 4, GDT_Float32, creation.List()));
  if (dataset == nullptr) return PathError(path, "cannot create the GeoTIFF");

  const double easting = placement.epsg == 0 ? 0.0 : placement.world_origin_m.x();
  const double northing = placement.epsg == 0 ? 0.0 : placement.world_origin_m.y();
  const auto height = static_cast<float>(placement.epsg == 0 ? 0.0 : placement.world_origin_m.z());
  // Top-left corner, pixel size; a north-up raster has no rotation terms.
  double transform[6] = {easting + grid.origin_m.x(),
                         grid.resolution_m,
                         0.0,
                         northing + grid.origin_m.y() + grid.rows * grid.resolution_m,
                         0.0,
                         -grid.resolution_m};
  if (dataset->SetGeoTransform(transform) != CE_None || dataset->SetSpatialRef(&*srs) != CE_None) {
    return PathError(path, "writing the georeferencing");
  }
  SetMapMetadata(map, map_in_world_frame, *dataset);
  const BandContent bands[] = {
      {kGeoTiffElevationBand, "elevation_m", "m", NorthUpRows(grid, map.elevation_m, height)},
      {kGeoTiffUpperBoundBand, "upper_bound_m", "m", NorthUpRows(grid, map.upper_bound_m, height)},
      {kGeoTiffStddevBand, "stddev_m", "m", NorthUpRows(grid, map.stddev_m, 0.0f)},
      {kGeoTiffLabelBand, "label (0 UNKNOWN, 1 OCCLUDED, 2 KNOWN)", "",
       NorthUpRows(grid, LabelsAsFloat(map.label), 0.0f)},
  };
  for (const BandContent& band : bands) {
    if (absl::Status status = WriteBand(grid, band, path, *dataset); !status.ok()) return status;
  }
  // Writing the compressed strips happens at close, and GDALClose returns
  // nothing: its failure shows only as the last error.
  CPLErrorReset();
  dataset.reset();
  if (CPLGetLastErrorType() == CE_Failure || CPLGetLastErrorType() == CE_Fatal) {
    return PathError(path, "finishing the GeoTIFF");
  }
  return absl::OkStatus();
}

}  // namespace locus::client
