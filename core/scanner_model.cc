#include "core/scanner_model.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::core {
Eigen::Vector3d ScannerModel::RayThrough(double row, double col) const {
  const double azimuth = AzimuthOfCol(col);
  const double elevation = ElevationOfRow(row);
  const double cos_e = std::cos(elevation);
  return Eigen::Vector3d(cos_e * std::cos(azimuth), cos_e * std::sin(azimuth), std::sin(elevation));
}

ScannerRays ScannerModel::Rays() const {
  ScannerRays rays;
  rays.cos_azimuth.resize(cols);
  rays.sin_azimuth.resize(cols);
  rays.cos_elevation.resize(rows);
  rays.sin_elevation.resize(rows);
  for (int c = 0; c < cols; ++c) {
    const double a = AzimuthOfCol(c);
    rays.cos_azimuth[c] = std::cos(a);
    rays.sin_azimuth[c] = std::sin(a);
  }
  for (int r = 0; r < rows; ++r) {
    const double e = ElevationOfRow(r);
    rays.cos_elevation[r] = std::cos(e);
    rays.sin_elevation[r] = std::sin(e);
  }
  return rays;
}

ViewCone ScannerModel::Cone(double margin_px) const {
  constexpr double kLimitRad = 0.5 * scanner_model_internal::kPi - 1e-3;
  ViewCone view;
  // The angles of the column and row margin_px beyond the first.
  view.half_azimuth_rad = std::min(AzimuthOfCol(-margin_px), kLimitRad);
  view.half_elevation_rad = std::min(ElevationOfRow(-margin_px), kLimitRad);
  view.cos_half_azimuth = std::cos(view.half_azimuth_rad);
  view.sin_half_azimuth = std::sin(view.half_azimuth_rad);
  view.tan_half_azimuth = std::tan(view.half_azimuth_rad);
  view.tan_half_elevation = std::tan(view.half_elevation_rad);
  return view;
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
