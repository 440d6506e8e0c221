#ifndef LOCUS_CORE_SCANNER_MODEL_H_
#define LOCUS_CORE_SCANNER_MODEL_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "Eigen/Core"
#include "absl/status/status.h"

namespace locus::core {

namespace scanner_model_internal {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTanPiOver12 = 0.26794919243112270;  // 2 - sqrt(3)
inline constexpr double kInvSqrt3 = 0.57735026918962576;

// atan(u) for |u| <= tan(pi/12) by its series to u^15: the error is below
// u^17/17 < 2e-11 rad.
constexpr double AtanSmall(double u) {
  const double u2 = u * u;
  return u *
         (1.0 + u2 * (-1.0 / 3 +
                      u2 * (1.0 / 5 +
                            u2 * (-1.0 / 7 +
                                  u2 * (1.0 / 9 +
                                        u2 * (-1.0 / 11 + u2 * (1.0 / 13 + u2 * (-1.0 / 15))))))));
}

// atan(a) for a in [0, 1] by the series after one argument reduction
// (at compile time: it builds the table below).
constexpr double AtanUnitSeries(double a) {
  return a > kTanPiOver12 ? kPi / 6 + AtanSmall((a - kInvSqrt3) / (1.0 + a * kInvSqrt3))
                          : AtanSmall(a);
}

// atan on [0, 1] as one cubic per interval of h = 1/kAtanIntervals, matching
// the value and the slope at both ends (Hermite): the error is below
// h^4 / 384 times the largest fourth derivative (< 5), under 1e-12 rad.
inline constexpr int kAtanIntervals = 512;
struct AtanCubic {
  double c0, c1, c2, c3;  // in u, the position within the interval, in [0, 1]
};
constexpr std::array<AtanCubic, kAtanIntervals> MakeAtanTable() {
  std::array<AtanCubic, kAtanIntervals> table{};
  constexpr double h = 1.0 / kAtanIntervals;
  for (int k = 0; k < kAtanIntervals; ++k) {
    const double t0 = k * h, t1 = (k + 1) * h;
    const double f0 = AtanUnitSeries(t0), f1 = AtanUnitSeries(t1);
    const double d0 = h / (1.0 + t0 * t0), d1 = h / (1.0 + t1 * t1);
    table[k] = {f0, d0, 3.0 * (f1 - f0) - 2.0 * d0 - d1, 2.0 * (f0 - f1) + d0 + d1};
  }
  return table;
}
inline constexpr std::array<AtanCubic, kAtanIntervals> kAtanTable = MakeAtanTable();

// atan(a) for a in [0, 1].
inline double AtanUnit(double a) {
  const double x = a * kAtanIntervals;
  const int k = x < kAtanIntervals - 1 ? static_cast<int>(x) : kAtanIntervals - 1;
  const double u = x - k;
  const AtanCubic& c = kAtanTable[k];
  return c.c0 + u * (c.c1 + u * (c.c2 + u * c.c3));
}

}  // namespace scanner_model_internal

// atan2(y, x) for x > 0, within 1e-10 rad of std::atan2 and several times
// faster (one division and a table cubic): the projection's innermost call,
// inline so the solver's loops keep it in registers.
inline double AtanOfRatio(double y, double x) {
  using namespace scanner_model_internal;
  const double abs_y = std::abs(y);
  const double angle = abs_y <= x ? AtanUnit(abs_y / x) : kPi / 2 - AtanUnit(x / abs_y);
  return std::copysign(angle, y);
}

// atan2(y, x) for x > 0 in float, branch-free so that a loop of them
// vectorises (four to an SSE2 register): Cephes' atanf, one division after
// reducing the angle to within pi/8 of 0, pi/4 or pi/2, and its polynomial,
// whose error is a few float ulps of the angle (relative, so a few 1e-7 of a
// pixel's angle times the pixels across the field of view: under 1e-3 px at
// 4096 columns; core_scanner_model_test measures it against std::atan2).
inline float AtanOfRatioFloat(float y, float x) {
  constexpr float kTan3PiOver8 = 2.41421356f, kTanPiOver8 = 0.41421356f;
  const float abs_y = std::abs(y);
  const bool beyond_3pi_8 = abs_y > kTan3PiOver8 * x;
  const bool beyond_pi_8 = abs_y > kTanPiOver8 * x;
  const float num = beyond_3pi_8 ? -x : (beyond_pi_8 ? abs_y - x : abs_y);
  const float den = beyond_3pi_8 ? abs_y : (beyond_pi_8 ? abs_y + x : x);
  const float offset = beyond_3pi_8 ? 1.57079633f : (beyond_pi_8 ? 0.785398163f : 0.0f);
  const float a = num / den, a2 = a * a;
  const float atan_a =
      (((8.05374449538e-2f * a2 - 1.38776856032e-1f) * a2 + 1.99777106478e-1f) * a2 -
       3.33329491539e-1f) *
          a2 * a +
      a;
  return std::copysign(offset + atan_a, y);
}

#if defined(__SSE2__)
namespace scanner_model_internal {
// AtanOfRatioFloat on four lanes, operation for operation.
inline __m128 AtanOfRatioFour(__m128 y, __m128 x) {
  const __m128 sign_bit = _mm_set1_ps(-0.0f);
  const __m128 abs_y = _mm_andnot_ps(sign_bit, y);
  const __m128 beyond_3pi_8 = _mm_cmpgt_ps(abs_y, _mm_mul_ps(_mm_set1_ps(2.41421356f), x));
  const __m128 beyond_pi_8 = _mm_cmpgt_ps(abs_y, _mm_mul_ps(_mm_set1_ps(0.41421356f), x));
  const auto select = [](__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  };
  const __m128 num = select(beyond_3pi_8, _mm_xor_ps(x, sign_bit),
                            select(beyond_pi_8, _mm_sub_ps(abs_y, x), abs_y));
  const __m128 den = select(beyond_3pi_8, abs_y, select(beyond_pi_8, _mm_add_ps(abs_y, x), x));
  const __m128 offset = select(beyond_3pi_8, _mm_set1_ps(1.57079633f),
                               select(beyond_pi_8, _mm_set1_ps(0.785398163f), _mm_setzero_ps()));
  const __m128 a = _mm_div_ps(num, den), a2 = _mm_mul_ps(a, a);
  __m128 poly =
      _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(8.05374449538e-2f), a2), _mm_set1_ps(1.38776856032e-1f));
  poly = _mm_add_ps(_mm_mul_ps(poly, a2), _mm_set1_ps(1.99777106478e-1f));
  poly = _mm_sub_ps(_mm_mul_ps(poly, a2), _mm_set1_ps(3.33329491539e-1f));
  const __m128 atan_a = _mm_add_ps(_mm_mul_ps(_mm_mul_ps(poly, a2), a), a);
  // copysign(offset + atan_a, y)
  return _mm_or_ps(_mm_andnot_ps(sign_bit, _mm_add_ps(offset, atan_a)), _mm_and_ps(sign_bit, y));
}
}  // namespace scanner_model_internal
#endif

inline constexpr double kInvSqrt12 = 0.28867513459481287;

// Largest value of a 12-bit range or reflectance sample.
inline constexpr uint16_t kMaxCounts12Bit = 4095;

// Physical ranges of a scanner's geometry and range conversion: what a real
// rangefinder can have (the wire contract quotes each in its field).
inline constexpr int kMinImageSidePx = 2;
inline constexpr int kMaxImageSidePx = 4096;
// A milliradian (0.06 degrees) to 3.1 rad (178 degrees): a ray must leave
// the sensor forwards (x > 0).
inline constexpr double kMinFieldOfViewRad = 1e-3;
inline constexpr double kMaxFieldOfViewRad = 3.1;
// The range at count 0, metres either way.
inline constexpr double kMaxAbsRangeOffsetM = 100.0;
// 4095 counts span 4 cm to 4 km.
inline constexpr double kMinScaleMPerCount = 1e-5;
inline constexpr double kMaxScaleMPerCount = 1.0;
inline constexpr double kMinAmbiguityIntervalM = 0.1;
inline constexpr double kMaxAmbiguityIntervalM = 10'000.0;
inline constexpr double kMaxRangeStddevM = 10.0;

// Where a sensor-frame point lands in the image. `row` and `col` are
// continuous image coordinates in which the centre of pixel (r, c) is at
// (r, c) exactly; `range_m` is the Euclidean distance from the sensor origin.
struct PixelProjection {
  double row = 0.0;
  double col = 0.0;
  double range_m = 0.0;
};

// ScannerModel's projection with its image scales worked out once
// (ScannerModel::Scales): the solver's innermost call, inline.
struct PixelScales {
  double cols_per_rad = 0.0, rows_per_rad = 0.0;
  double col_at_zero_azimuth = 0.0, row_at_zero_elevation = 0.0;

  // ScannerModel::Project.
  std::optional<PixelProjection> Project(const Eigen::Vector3d& p) const {
    if (!(p.x() > 0.0)) return std::nullopt;
    // sqrt, not hypot: no overflow is possible at terrain scales.
    const double horizontal_sq = p.x() * p.x() + p.y() * p.y();
    PixelProjection out;
    out.col = col_at_zero_azimuth - AtanOfRatio(p.y(), p.x()) * cols_per_rad;
    out.row = row_at_zero_elevation - AtanOfRatio(p.z(), std::sqrt(horizontal_sq)) * rows_per_rad;
    out.range_m = std::sqrt(horizontal_sq + p.z() * p.z());
    return out;
  }

  // Project for four points at once in float (a vectorised loop, SSE2 on
  // x86-64): for points with x > 0; the others' results mean nothing.
  // Float carries a few 1e-7 of the range, far below the range counts'
  // quantisation (4095 counts span the ranges), and of the angles
  // (AtanOfRatioFloat).
  static constexpr int kLanes = 4;
  struct Four {
    alignas(16) float x[kLanes], y[kLanes], z[kLanes];            // in: sensor-frame points
    alignas(16) float row[kLanes], col[kLanes], range_m[kLanes];  // out
  };
  void ProjectFour(Four* four) const {
    const float col0 = static_cast<float>(col_at_zero_azimuth);
    const float row0 = static_cast<float>(row_at_zero_elevation);
    const float col_scale = static_cast<float>(cols_per_rad);
    const float row_scale = static_cast<float>(rows_per_rad);
#if defined(__SSE2__)
    // The loop below as SSE2 (which GCC does not vectorise itself): the
    // same operations lane by lane, so the same results bit for bit.
    using scanner_model_internal::AtanOfRatioFour;
    const __m128 x = _mm_load_ps(four->x), y = _mm_load_ps(four->y), z = _mm_load_ps(four->z);
    const __m128 horizontal_sq = _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
    _mm_store_ps(four->col, _mm_sub_ps(_mm_set1_ps(col0),
                                       _mm_mul_ps(AtanOfRatioFour(y, x), _mm_set1_ps(col_scale))));
    _mm_store_ps(four->row, _mm_sub_ps(_mm_set1_ps(row0),
                                       _mm_mul_ps(AtanOfRatioFour(z, _mm_sqrt_ps(horizontal_sq)),
                                                  _mm_set1_ps(row_scale))));
    _mm_store_ps(four->range_m, _mm_sqrt_ps(_mm_add_ps(horizontal_sq, _mm_mul_ps(z, z))));
#else
    for (int l = 0; l < kLanes; ++l) {
      const float x = four->x[l], y = four->y[l], z = four->z[l];
      const float horizontal_sq = x * x + y * y;
      four->col[l] = col0 - AtanOfRatioFloat(y, x) * col_scale;
      four->row[l] = row0 - AtanOfRatioFloat(z, std::sqrt(horizontal_sq)) * row_scale;
      four->range_m[l] = std::sqrt(horizontal_sq + z * z);
    }
#endif
  }
};

// The field of view as a cone of sensor-frame directions: x > 0, azimuth
// within +-half_azimuth_rad and elevation within +-half_elevation_rad
// (ScannerModel::Cone gives it for a margin of pixels around the
// outermost pixel centres). Every test of whether something may land in
// the image, or surely does, is one of these with its margin.
struct ViewCone {
  double half_azimuth_rad = 0.0, half_elevation_rad = 0.0;
  double cos_half_azimuth = 0.0, sin_half_azimuth = 0.0;
  double tan_half_azimuth = 0.0, tan_half_elevation = 0.0;

  // Inside the pyramid x > 0, |y| <= x tan(a), |z| <= x tan(e), which holds
  // only directions of the cone (the pyramid's elevation limit is the
  // tighter, |z| / x <= tan(e) where |z| / horizontal is the cone's).
  bool PyramidHolds(const Eigen::Vector3d& p) const {
    return p.x() > 0.0 && std::abs(p.y()) <= p.x() * tan_half_azimuth &&
           std::abs(p.z()) <= p.x() * tan_half_elevation;
  }
  // Beyond one side of the cone, as half-spaces (each convex, so a convex
  // hull lies beyond it when its corners do).
  bool Behind(const Eigen::Vector3d& p) const { return p.x() <= 0.0; }
  bool LeftOf(const Eigen::Vector3d& p) const {
    return p.y() * cos_half_azimuth - p.x() * sin_half_azimuth > 0.0;
  }
  bool RightOf(const Eigen::Vector3d& p) const {
    return p.y() * cos_half_azimuth + p.x() * sin_half_azimuth < 0.0;
  }
  bool Above(const Eigen::Vector3d& p) const {
    return p.z() > tan_half_elevation * std::sqrt(p.x() * p.x() + p.y() * p.y());
  }
  bool Below(const Eigen::Vector3d& p) const {
    return p.z() < -tan_half_elevation * std::sqrt(p.x() * p.x() + p.y() * p.y());
  }
};

// The pixels' rays as per-column and per-row factors (the ray separates:
// (cos e cos a, cos e sin a, sin e)), for a pass over every pixel of a
// frame without a sine or cosine per pixel (ScannerModel::Rays).
struct ScannerRays {
  std::vector<double> cos_azimuth, sin_azimuth;      // per column
  std::vector<double> cos_elevation, sin_elevation;  // per row

  // The sensor-frame point at `range_m` along pixel (row, col)'s ray.
  Eigen::Vector3d PointAt(int row, int col, double range_m) const {
    return Eigen::Vector3d(range_m * cos_elevation[row] * cos_azimuth[col],
                           range_m * cos_elevation[row] * sin_azimuth[col],
                           range_m * sin_elevation[row]);
  }
};

// Geometry of the scanning rangefinder (the paper's Perceptron scanner).
//
// Sensor frame: x along the boresight, y left, z up. Pixel (row 0, col 0) is
// top-left. Azimuth decreases to the right and elevation downwards, evenly
// spaced over the fields of view, pixel centres at half-pixel offsets:
//   azimuth(c)   =  azimuth_fov/2   - (c + 0.5) * azimuth_fov / cols
//   elevation(r) =  elevation_fov/2 - (r + 0.5) * elevation_fov / rows
// and the ray is (cos e cos a, cos e sin a, sin e).
struct ScannerModel {
  int rows = 256;
  int cols = 256;
  double azimuth_fov_rad = 1.0471975511965976;    // 60 degrees
  double elevation_fov_rad = 1.0471975511965976;  // 60 degrees

  // The angles of continuous image coordinates: the one place of the
  // pixel-to-ray formula above.
  double AzimuthOfCol(double col) const {
    return 0.5 * azimuth_fov_rad - (col + 0.5) * azimuth_fov_rad / cols;
  }
  double ElevationOfRow(double row) const {
    return 0.5 * elevation_fov_rad - (row + 0.5) * elevation_fov_rad / rows;
  }
  // Unit ray through continuous image coordinates (row, col).
  Eigen::Vector3d RayThrough(double row, double col) const;
  // Every pixel's ray, as per-column and per-row factors.
  ScannerRays Rays() const;

  // Unit ray through the centre of pixel (row, col).
  Eigen::Vector3d RayForPixel(int row, int col) const { return RayThrough(row, col); }

  // Projects a sensor-frame point. Returns nullopt for the origin or a point
  // behind the sensor (x <= 0). The result may lie outside the image: check
  // with Contains().
  std::optional<PixelProjection> Project(const Eigen::Vector3d& p_sensor) const {
    return Scales().Project(p_sensor);
  }
  // The image scales Project works with, for a loop of projections.
  PixelScales Scales() const {
    return {cols / azimuth_fov_rad, rows / elevation_fov_rad, 0.5 * cols - 0.5, 0.5 * rows - 0.5};
  }
  // The cone of directions within `margin_px` pixels beyond the outermost
  // pixel centres (a negative margin: inside them), each half angle at most
  // just under pi/2 (a cone of half angle pi/2 has no tangent).
  ViewCone Cone(double margin_px) const;

  // True when continuous coordinates lie within the image, pixel centres
  // spanning [0, rows-1] x [0, cols-1].
  bool Contains(double row, double col) const {
    return row >= 0.0 && col >= 0.0 && row <= rows - 1 && col <= cols - 1;
  }

  // Angular size of one pixel (radians), the larger of the two axes.
  double PixelAngleRad() const;

  // OK when rows and cols are in [kMinImageSidePx, kMaxImageSidePx] and the
  // fields of view in [kMinFieldOfViewRad, kMaxFieldOfViewRad];
  // INVALID_ARGUMENT naming the field (core::FieldError) otherwise.
  absl::Status Validate() const;
};

// Conversion between 12-bit range counts and metres:
//   metres = offset_m + scale_m_per_count * counts.
// A phase-measuring scanner folds ranges modulo `ambiguity_interval_m`
// (about 40 m for the paper's sensor), so counts cover one interval.
struct RangeConversion {
  double offset_m = 0.0;
  double scale_m_per_count = 40.0 / 4096.0;
  double ambiguity_interval_m = 40.0;
  // One-sigma range precision of the sensor (metres): the paper's 10-15 cm.
  // 0 is allowed (a noise-free simulation): see EstimateRangeStddevM.
  double range_stddev_m = 0.10;

  double MetresFromCounts(uint16_t counts) const { return offset_m + scale_m_per_count * counts; }

  // Nearest count, clamped to [0, 4095].
  uint16_t CountsFromMetres(double range_m) const;

  // The range precision the Locus method weighs its estimates by:
  // range_stddev_m, floored at the quantisation noise of the counts,
  // scale_m_per_count / sqrt(12). Rounding to counts is noise no scanner
  // avoids, and a stddev of 0 would give an estimate infinite weight.
  double EstimateRangeStddevM() const {
    return std::max(range_stddev_m, scale_m_per_count * kInvSqrt12);
  }

  // OK when |offset_m| <= kMaxAbsRangeOffsetM, the scale, the interval and
  // the stddev within their k{Min,Max}... ranges (the stddev in [0,
  // kMaxRangeStddevM]); INVALID_ARGUMENT naming the field (core::FieldError)
  // otherwise.
  absl::Status Validate() const;
};

}  // namespace locus::core

#endif  // LOCUS_CORE_SCANNER_MODEL_H_
