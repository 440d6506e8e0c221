#include "sensor_bridge/sim/dem_terrain.h"

#include <cmath>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "cpl_error.h"
#include "gdal_priv.h"
#include "sensor_bridge/sim/npy_grid.h"

namespace locus::sim {
namespace {

absl::Status ValidateOptions(const DemTerrainOptions& options, const std::string& path) {
  if (!(std::isfinite(options.pixel_size_m) && options.pixel_size_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": pixel_size_m must be finite and > 0, got ", options.pixel_size_m));
  }
  if (!(std::isfinite(options.vertical_scale) && options.vertical_scale > 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": vertical_scale must be finite and > 0, got ", options.vertical_scale));
  }
  if (!options.centre_offset_m.allFinite() || !options.start_xy_m.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": centre_offset_m and start_xy_m must be finite"));
  }
  return absl::OkStatus();
}

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(GDALDataset::ToHandle(dataset)); }
};

absl::StatusOr<DemGrid> ReadGdalGrid(const std::string& path) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  // GDAL's messages go to the status (CPLGetLastErrorMsg), not to stderr.
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const absl::Cleanup pop_handler = [] { CPLPopErrorHandler(); };
  CPLErrorReset();
  std::unique_ptr<GDALDataset, DatasetCloser> dataset(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (dataset == nullptr || dataset->GetRasterCount() < 1) {
    return absl::NotFoundError(
        absl::StrCat(path, ": cannot be read as a raster: ", CPLGetLastErrorMsg()));
  }
  GDALRasterBand* band = dataset->GetRasterBand(1);
  if (GDALGetDataTypeSizeBits(band->GetRasterDataType()) <= 8) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": 8-bit samples (",
                                                   GDALGetDataTypeName(band->GetRasterDataType()),
                                                   ") are a picture, not an elevation model"));
  }
  DemGrid grid;
  grid.rows = dataset->GetRasterYSize();
  grid.cols = dataset->GetRasterXSize();
  double transform[6];
  if (dataset->GetGeoTransform(transform) == CE_None) {
    if (transform[2] != 0.0 || transform[4] != 0.0 ||
        std::abs(std::abs(transform[1]) - std::abs(transform[5])) > 1e-9 * std::abs(transform[1])) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": the georeference is rotated or its pixels are not square (",
                       transform[1], " x ", transform[5], "); reproject it first"));
    }
    grid.pixel_size_m = std::abs(transform[1]);
  }
  grid.values.resize(static_cast<std::size_t>(grid.rows) * grid.cols);
  if (band->RasterIO(GF_Read, 0, 0, grid.cols, grid.rows, grid.values.data(), grid.cols, grid.rows,
                     GDT_Float64, 0, 0) != CE_None) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot read its samples: ", CPLGetLastErrorMsg()));
  }
  int has_no_data = 0;
  const double no_data = band->GetNoDataValue(&has_no_data);
  if (has_no_data) {
    for (std::size_t i = 0; i < grid.values.size(); ++i) {
      if (grid.values[i] == no_data) grid.values[i] = std::nan("");
    }
  }
  return grid;
}

}  // namespace

absl::StatusOr<DemGrid> ReadDemGrid(const std::string& path) {
  DemGrid grid;
  if (absl::EndsWithIgnoreCase(path, ".npy")) {
    absl::StatusOr<NpyGrid> npy = ReadNpyGrid(path);
    if (!npy.ok()) return npy.status();
    grid.rows = npy->rows;
    grid.cols = npy->cols;
    grid.values = std::move(npy->values);
  } else {
    absl::StatusOr<DemGrid> read = ReadGdalGrid(path);
    if (!read.ok()) return read.status();
    grid = *std::move(read);
  }
  if (grid.rows < 2 || grid.cols < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": raster is ", grid.rows, " x ", grid.cols, ", need at least 2 x 2"));
  }
  for (std::size_t i = 0; i < grid.values.size(); ++i) {
    if (!std::isfinite(grid.values[i])) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": sample at image row ", i / grid.cols,
                                                     ", col ", i % grid.cols,
                                                     " is not finite (no-data)"));
    }
  }
  return grid;
}

absl::StatusOr<HeightField> DemTerrainFromGrid(const DemGrid& grid,
                                               const DemTerrainOptions& options,
                                               const std::string& name) {
  if (absl::Status status = ValidateOptions(options, name); !status.ok()) return status;
  const int rows = grid.rows, cols = grid.cols;
  std::vector<float> samples(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      samples[static_cast<std::size_t>(r) * cols + c] = static_cast<float>(
          grid.values[static_cast<std::size_t>(rows - 1 - r) * cols + c] * options.vertical_scale);
    }
  }
  const double res = options.pixel_size_m;
  const Eigen::Vector2d half_extent(0.5 * (cols - 1) * res, 0.5 * (rows - 1) * res);
  const Eigen::Vector2d origin = options.start_xy_m + options.centre_offset_m - half_extent;
  absl::StatusOr<HeightField> unshifted = HeightField::Create(origin, res, rows, cols, samples);
  if (!unshifted.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", unshifted.status().message()));
  }
  const float start_z =
      static_cast<float>(unshifted->HeightAt(options.start_xy_m.x(), options.start_xy_m.y()));
  for (float& z : samples) z -= start_z;
  return HeightField::Create(origin, res, rows, cols, std::move(samples));
}

absl::StatusOr<HeightField> LoadDemTerrain(const std::string& path,
                                           const DemTerrainOptions& options) {
  if (absl::Status status = ValidateOptions(options, path); !status.ok()) return status;
  absl::StatusOr<DemGrid> grid = ReadDemGrid(path);
  if (!grid.ok()) return grid.status();
  return DemTerrainFromGrid(*grid, options, path);
}

}  // namespace locus::sim
