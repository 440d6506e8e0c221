#include "core/scanner_model.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace locus::core {
Eigen::Vector3d ScannerModel::RayThrough(double row, double col) const {
  const double azimuth = 0.5 * azimuth_fov_rad - (col + 0.5) * azimuth_fov_rad / cols;
  const double elevation = 0.5 * elevation_fov_rad - (row + 0.5) * elevation_fov_rad / rows;
  const double cos_e = std::cos(elevation);
  return Eigen::Vector3d(cos_e * std::cos(azimuth), cos_e * std::sin(azimuth),
                         std::sin(elevation));
}

std::optional<PixelProjection> ScannerModel::Project(const Eigen::Vector3d& p_sensor) const {
  if (!(p_sensor.x() > 0.0)) return std::nullopt;
  // sqrt, not hypot: no overflow is possible at terrain scales, and this is
  // the solver's innermost call.
  const double horizontal = std::sqrt(p_sensor.x() * p_sensor.x() + p_sensor.y() * p_sensor.y());
  const double azimuth = AtanOfRatio(p_sensor.y(), p_sensor.x());
  const double elevation = AtanOfRatio(p_sensor.z(), horizontal);
  PixelProjection out;
  out.col = (0.5 * azimuth_fov_rad - azimuth) * cols / azimuth_fov_rad - 0.5;
  out.row = (0.5 * elevation_fov_rad - elevation) * rows / elevation_fov_rad - 0.5;
  out.range_m = p_sensor.norm();
  return out;
}

double ScannerModel::PixelAngleRad() const {
  return std::max(azimuth_fov_rad / cols, elevation_fov_rad / rows);
}

absl::Status ScannerModel::Validate() const {
  if (rows < 2 || rows > 4096) {
    return absl::InvalidArgumentError(absl::StrCat("scanner.rows: must be in [2, 4096], got ", rows));
  }
  if (cols < 2 || cols > 4096) {
    return absl::InvalidArgumentError(absl::StrCat("scanner.cols: must be in [2, 4096], got ", cols));
  }
  if (!(azimuth_fov_rad > 0.0 && azimuth_fov_rad < M_PI)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scanner.azimuth_fov_rad: must be in (0, pi), got ", azimuth_fov_rad));
  }
  if (!(elevation_fov_rad > 0.0 && elevation_fov_rad < M_PI)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scanner.elevation_fov_rad: must be in (0, pi), got ", elevation_fov_rad));
  }
  return absl::OkStatus();
}

uint16_t RangeConversion::CountsFromMetres(double range_m) const {
  const double counts = std::round((range_m - offset_m) / scale_m_per_count);
  return static_cast<uint16_t>(std::clamp(counts, 0.0, static_cast<double>(kMaxCounts12Bit)));
}

absl::Status RangeConversion::Validate() const {
  if (!std::isfinite(offset_m)) {
    return absl::InvalidArgumentError("range_conversion.offset_m: must be finite");
  }
  if (!(std::isfinite(scale_m_per_count) && scale_m_per_count > 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "range_conversion.scale_m_per_count: must be finite and > 0, got ", scale_m_per_count));
  }
  if (!(std::isfinite(ambiguity_interval_m) && ambiguity_interval_m > 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "range_conversion.ambiguity_interval_m: must be finite and > 0, got ", ambiguity_interval_m));
  }
  if (!(std::isfinite(range_stddev_m) && range_stddev_m >= 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "range_conversion.range_stddev_m: must be finite and >= 0, got ", range_stddev_m));
  }
  return absl::OkStatus();
}

}  // namespace locus::core
