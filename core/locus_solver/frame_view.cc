#include "core/locus_solver/frame_view.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace locus::core::solver {
namespace {

// SampleFour writes a sample as six 4-byte fields, the four floats first.
static_assert(sizeof(LineSample) == 6 * sizeof(float) && offsetof(LineSample, f_m) == 0 &&
              offsetof(LineSample, col) == 4 * sizeof(float));

// A bilinear sample's point lies within far less than this of the hull of
// its four pixels' points (metres).
constexpr double kAboveValidPointsMarginM = 0.01;
// The field of view's margins, in pixels beyond the outermost pixel
// centres: what may land in the image, and what surely does.
constexpr double kViewMarginPx = 0.1;
constexpr double kInnerViewMarginPx = -1.0;

}  // namespace

// Map-frame heights spanned by the corners of a frame's world bounding box
// of valid points; empty (min_m = +infinity, max_m = -infinity) for a
// frame without one.
ElevationBand HeightsOfValidPoints(const PreprocessedFrame& frame, const Pose3& world_in_map) {
  ElevationBand heights{std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  if (frame.valid_pixels == 0) return heights;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p(
        (corner & 1) ? frame.points_max_world_m.x() : frame.points_min_world_m.x(),
        (corner & 2) ? frame.points_max_world_m.y() : frame.points_min_world_m.y(),
        (corner & 4) ? frame.points_max_world_m.z() : frame.points_min_world_m.z());
    const double z = (world_in_map * p).z();
    heights.min_m = std::min(heights.min_m, z);
    heights.max_m = std::max(heights.max_m, z);
  }
  return heights;
}

FrameView::FrameView(const PreprocessedFrame& frame, const Pose3& map_in_world,
                     const LocusSolverOptions& options)
    : frame_(frame),
      map_in_sensor_(frame.world_in_sensor * map_in_world),
      noise_fit_min_stddev_m_(options.noise_fit_min_stddev_m),
      noise_fit_half_window_(options.noise_fit_half_window),
      noise_fit_half_window_px_(options.noise_fit_half_window_rad /
                                frame.frame.scanner.PixelAngleRad()),
      occlusion_margin_sigmas_(options.occlusion_margin_sigmas) {
  // Above the frame's highest valid point, with the sensor above it too,
  // no sample can lie behind the measured surface (f <= 0).
  const double sensor_z_m = map_in_sensor_.inverse().translation().z();
  const double top_m =
      HeightsOfValidPoints(frame, map_in_world.inverse()).max_m + kAboveValidPointsMarginM;
  if (sensor_z_m > top_m) free_above_m_ = top_m;
  const ScannerModel& scanner = frame.frame.scanner;
  scales_ = scanner.Scales();
  last_row_ = scanner.rows - 1;
  last_col_ = scanner.cols - 1;
  last_quad_row_ = frame.quad_ok.rows - 1;
  last_quad_col_ = frame.quad_ok.cols - 1;
  quad_ok_ = frame.quad_ok.ptr<uint8_t>(0);
  quad_ok_row_bytes_ = static_cast<std::ptrdiff_t>(frame.quad_ok.step1());
  range_m_ = frame.range_m.ptr<float>(0);
  range_row_floats_ = static_cast<std::ptrdiff_t>(frame.range_m.step1());
  view_ = scanner.Cone(kViewMarginPx);
  inner_view_ = scanner.Cone(kInnerViewMarginPx);
  const Eigen::Vector3d up = map_in_sensor_.linear().col(2);
  line_view_.tan_sq_half_elevation = view_.tan_half_elevation * view_.tan_half_elevation;
  line_view_.up = up;
  line_view_.plane_dot_up = {up.x(),
                             view_.sin_half_azimuth * up.x() - view_.cos_half_azimuth * up.y(),
                             view_.sin_half_azimuth * up.x() + view_.cos_half_azimuth * up.y()};
  line_view_.cone_a =
      line_view_.tan_sq_half_elevation * (up.x() * up.x() + up.y() * up.y()) - up.z() * up.z();
}

FrameView::FloatLine FrameView::LineInFloat(const Eigen::Vector3d& base, double z_top_m,
                                            double dz_m) const {
  const Eigen::Vector3d up = map_in_sensor_.linear().col(2);
  const Eigen::Vector3d top = base + z_top_m * up, step = -dz_m * up;
  FloatLine line;
  for (int k = 0; k < 3; ++k) {
    line.top[k] = static_cast<float>(top[k]);
    line.step[k] = static_cast<float>(step[k]);
  }
  line.top[3] = line.step[3] = 0.0f;
  return line;
}

void FrameView::SampleFour(const FloatLine& line, int first, LineSample* ring,
                           int ring_mask) const {
  constexpr int kLanes = PixelScales::kLanes;
  PixelScales::Four four;
#if defined(__SSE2__)
  {
    const __m128 index =
        _mm_cvtepi32_ps(_mm_add_epi32(_mm_set1_epi32(first), _mm_set_epi32(3, 2, 1, 0)));
    float* const out[3] = {four.x, four.y, four.z};
    for (int k = 0; k < 3; ++k) {
      _mm_store_ps(out[k], _mm_add_ps(_mm_set1_ps(line.top[k]),
                                      _mm_mul_ps(index, _mm_set1_ps(line.step[k]))));
    }
  }
#else
  for (int l = 0; l < kLanes; ++l) {
    const float index = static_cast<float>(first + l);
    four.x[l] = line.top[0] + index * line.step[0];
    four.y[l] = line.top[1] + index * line.step[1];
    four.z[l] = line.top[2] + index * line.step[2];
  }
#endif
  scales_.ProjectFour(&four);
  const float last_row = static_cast<float>(last_row_), last_col = static_cast<float>(last_col_);
#if defined(__SSE2__)
  // The loop below as SSE2, the same operations lane by lane: the image
  // test, the quad and the bilinear weights four at a time, the reads of
  // the range image lane by lane (two 8-byte pairs each).
  const __m128 zero = _mm_setzero_ps();
  const __m128 row = _mm_load_ps(four.row), col = _mm_load_ps(four.col);
  const __m128 inside = _mm_and_ps(
      _mm_and_ps(_mm_cmpgt_ps(_mm_load_ps(four.x), zero), _mm_cmpge_ps(row, zero)),
      _mm_and_ps(_mm_cmpge_ps(col, zero), _mm_and_ps(_mm_cmple_ps(row, _mm_set1_ps(last_row)),
                                                     _mm_cmple_ps(col, _mm_set1_ps(last_col)))));
  // Outside lanes read quad (0, 0), whatever their coordinates.
  const __m128 safe_row = _mm_and_ps(inside, row), safe_col = _mm_and_ps(inside, col);
  const __m128i r =
      _mm_cvttps_epi32(_mm_min_ps(safe_row, _mm_set1_ps(static_cast<float>(last_quad_row_))));
  const __m128i c =
      _mm_cvttps_epi32(_mm_min_ps(safe_col, _mm_set1_ps(static_cast<float>(last_quad_col_))));
  alignas(16) int32_t r_lane[kLanes], c_lane[kLanes];
  _mm_store_si128(reinterpret_cast<__m128i*>(r_lane), r);
  _mm_store_si128(reinterpret_cast<__m128i*>(c_lane), c);
  alignas(16) int32_t quad_lane[kLanes];
  __m128 upper01 = zero, upper23 = zero, lower01 = zero, lower23 = zero;
  for (int l = 0; l < kLanes; ++l) {
    quad_lane[l] = quad_ok_[r_lane[l] * quad_ok_row_bytes_ + c_lane[l]] ? -1 : 0;
  }
  {
    const auto pair = [&](int l, std::ptrdiff_t row_offset) {
      return reinterpret_cast<const __m64*>(
          range_m_ + (r_lane[l] + row_offset) * range_row_floats_ + c_lane[l]);
    };
    upper01 = _mm_loadh_pi(_mm_loadl_pi(upper01, pair(0, 0)), pair(1, 0));
    upper23 = _mm_loadh_pi(_mm_loadl_pi(upper23, pair(2, 0)), pair(3, 0));
    lower01 = _mm_loadh_pi(_mm_loadl_pi(lower01, pair(0, 1)), pair(1, 1));
    lower23 = _mm_loadh_pi(_mm_loadl_pi(lower23, pair(2, 1)), pair(3, 1));
  }
  const __m128 upper_left = _mm_shuffle_ps(upper01, upper23, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128 upper_right = _mm_shuffle_ps(upper01, upper23, _MM_SHUFFLE(3, 1, 3, 1));
  const __m128 lower_left = _mm_shuffle_ps(lower01, lower23, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128 lower_right = _mm_shuffle_ps(lower01, lower23, _MM_SHUFFLE(3, 1, 3, 1));
  const __m128 valid =
      _mm_and_ps(inside, _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<__m128i*>(quad_lane))));
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 u = _mm_sub_ps(safe_col, _mm_cvtepi32_ps(c));
  const __m128 v = _mm_sub_ps(safe_row, _mm_cvtepi32_ps(r));
  const __m128 one_u = _mm_sub_ps(one, u), one_v = _mm_sub_ps(one, v);
  const __m128 measured = _mm_add_ps(
      _mm_mul_ps(one_v, _mm_add_ps(_mm_mul_ps(one_u, upper_left), _mm_mul_ps(u, upper_right))),
      _mm_mul_ps(v, _mm_add_ps(_mm_mul_ps(one_u, lower_left), _mm_mul_ps(u, lower_right))));
  const __m128 f = _mm_sub_ps(measured, _mm_load_ps(four.range_m));
  __m128 field0 = _mm_and_ps(valid, f), field1 = _mm_and_ps(valid, measured);
  __m128 field2 = _mm_and_ps(valid, _mm_div_ps(f, measured)), field3 = _mm_and_ps(valid, row);
  const __m128 field4 = _mm_and_ps(valid, col);
  // Kind: kOutside 0, kInvalid 1, kValid 2.
  const __m128i kind = _mm_add_epi32(_mm_and_si128(_mm_castps_si128(inside), _mm_set1_epi32(1)),
                                     _mm_and_si128(_mm_castps_si128(valid), _mm_set1_epi32(1)));
  const __m128 kind_bits = _mm_castsi128_ps(kind);
  _MM_TRANSPOSE4_PS(field0, field1, field2, field3);
  const __m128 tail01 = _mm_unpacklo_ps(field4, kind_bits);
  const __m128 tail23 = _mm_unpackhi_ps(field4, kind_bits);
  const __m128 heads[kLanes] = {field0, field1, field2, field3};
  for (int l = 0; l < kLanes; ++l) {
    float* out = reinterpret_cast<float*>(&ring[(first + l) & ring_mask]);
    _mm_storeu_ps(out, heads[l]);
    if (l % 2 == 0) {
      _mm_storel_pi(reinterpret_cast<__m64*>(out + 4), l < 2 ? tail01 : tail23);
    } else {
      _mm_storeh_pi(reinterpret_cast<__m64*>(out + 4), l < 2 ? tail01 : tail23);
    }
  }
#else
  for (int l = 0; l < kLanes; ++l) {
    LineSample& out = ring[(first + l) & ring_mask];
    const float row = four.row[l], col = four.col[l];
    if (!(four.x[l] > 0.0f && row >= 0.0f && col >= 0.0f && row <= last_row && col <= last_col)) {
      out = {};
      continue;
    }
    const int r = std::min(static_cast<int>(row), last_quad_row_);
    const int c = std::min(static_cast<int>(col), last_quad_col_);
    if (!quad_ok_[r * quad_ok_row_bytes_ + c]) {
      out = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, LineSample::Kind::kInvalid};
      continue;
    }
    const float u = col - static_cast<float>(c), v = row - static_cast<float>(r);
    const float* upper = range_m_ + r * range_row_floats_ + c;
    const float* lower = upper + range_row_floats_;
    const float measured =
        (1 - v) * ((1 - u) * upper[0] + u * upper[1]) + v * ((1 - u) * lower[0] + u * lower[1]);
    const float f = measured - four.range_m[l];
    out = {f, measured, f / measured, row, col, LineSample::Kind::kValid};
  }
#endif
}

}  // namespace locus::core::solver
