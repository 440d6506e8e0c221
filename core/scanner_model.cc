#include "core/scanner_model.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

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
  const auto check_side = [](int side, absl::string_view field) {
    if (side >= kMinImageSidePx && side <= kMaxImageSidePx) return absl::OkStatus();
    return FieldError(field, absl::StrCat("must be in [", kMinImageSidePx, ", ", kMaxImageSidePx,
                                          "] pixels, got ", side));
  };
  LOCUS_RETURN_IF_ERROR(check_side(rows, "scanner.rows"));
  LOCUS_RETURN_IF_ERROR(check_side(cols, "scanner.cols"));
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(azimuth_fov_rad, kMinFieldOfViewRad, kMaxFieldOfViewRad,
                                          "rad", "scanner.azimuth_fov_rad"));
  return CheckFieldInRange(elevation_fov_rad, kMinFieldOfViewRad, kMaxFieldOfViewRad, "rad",
                           "scanner.elevation_fov_rad");
}

uint16_t RangeConversion::CountsFromMetres(double range_m) const {
  const double counts = std::round((range_m - offset_m) / scale_m_per_count);
  return static_cast<uint16_t>(std::clamp(counts, 0.0, static_cast<double>(kMaxCounts12Bit)));
}

absl::Status RangeConversion::Validate() const {
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(offset_m, -kMaxAbsRangeOffsetM, kMaxAbsRangeOffsetM, "m",
                                          "range_conversion.offset_m"));
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(scale_m_per_count, kMinScaleMPerCount, kMaxScaleMPerCount,
                                          "m per count", "range_conversion.scale_m_per_count"));
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(ambiguity_interval_m, kMinAmbiguityIntervalM,
                                          kMaxAmbiguityIntervalM, "m",
                                          "range_conversion.ambiguity_interval_m"));
  return CheckFieldInRange(range_stddev_m, 0.0, kMaxRangeStddevM, "m",
                           "range_conversion.range_stddev_m");
}

}  // namespace locus::core
