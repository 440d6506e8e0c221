#include "sensor_bridge/sim/dem_terrain.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"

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

}  // namespace

absl::StatusOr<HeightField> LoadDemTerrain(const std::string& path,
                                           const DemTerrainOptions& options) {
  if (absl::Status status = ValidateOptions(options, path); !status.ok()) return status;
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raw.empty()) return absl::NotFoundError(absl::StrCat(path, ": cannot be read as an image"));
  if (raw.channels() != 1 || (raw.depth() != CV_32F && raw.depth() != CV_64F)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": expected one Float32 (or Float64) band, got ", raw.channels(),
                     " channel(s) of OpenCV depth ", raw.depth()));
  }
  if (raw.rows < 2 || raw.cols < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": raster is ", raw.rows, " x ", raw.cols, ", need at least 2 x 2"));
  }
  cv::Mat1d heights;
  raw.convertTo(heights, CV_64F);
  const int rows = heights.rows, cols = heights.cols;
  std::vector<float> samples(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double z = heights(rows - 1 - r, c);
      if (!std::isfinite(z)) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": sample at image row ", rows - 1 - r,
                                                       ", col ", c, " is not finite (no-data)"));
      }
      samples[static_cast<std::size_t>(r) * cols + c] =
          static_cast<float>(z * options.vertical_scale);
    }
  }
  const double res = options.pixel_size_m;
  const Eigen::Vector2d half_extent(0.5 * (cols - 1) * res, 0.5 * (rows - 1) * res);
  const Eigen::Vector2d origin = options.start_xy_m + options.centre_offset_m - half_extent;
  absl::StatusOr<HeightField> unshifted = HeightField::Create(origin, res, rows, cols, samples);
  if (!unshifted.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", unshifted.status().message()));
  }
  const float start_z =
      static_cast<float>(unshifted->HeightAt(options.start_xy_m.x(), options.start_xy_m.y()));
  for (float& z : samples) z -= start_z;
  return HeightField::Create(origin, res, rows, cols, std::move(samples));
}

}  // namespace locus::sim
