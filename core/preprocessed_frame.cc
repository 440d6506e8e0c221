#include "core/preprocessed_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/status_macros.h"

namespace locus::core {
namespace {

constexpr float kInvalid = std::numeric_limits<float>::quiet_NaN();

cv::Mat1f RangesInMetres(const RangeFrame& frame, const PreprocessOptions& options) {
  cv::Mat1f range_m(frame.scanner.rows, frame.scanner.cols);
  for (int r = 0; r < range_m.rows; ++r) {
    float* out = range_m[r];
    for (int c = 0; c < range_m.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * range_m.cols + c;
      const bool returned = frame.reflectance[i] >= std::max<uint16_t>(options.min_reflectance, 1);
      out[c] = returned ? static_cast<float>(frame.conversion.MetresFromCounts(frame.range_counts[i]))
                        : kInvalid;
    }
  }
  return range_m;
}

// A quad is usable when its four pixels are valid and their spread stays
// below what one surface can produce between neighbouring pixels.
void MarkQuads(const RangeFrame& frame, const PreprocessOptions& options, PreprocessedFrame* out) {
  const cv::Mat1f& range = out->range_m;
  out->quad_ok = cv::Mat1b::zeros(range.rows - 1, range.cols - 1);
  out->edges = cv::Mat1b::zeros(range.rows, range.cols);
  const double noise_jump = options.discontinuity_noise_sigmas * frame.conversion.range_stddev_m;
  for (int r = 0; r + 1 < range.rows; ++r) {
    for (int c = 0; c + 1 < range.cols; ++c) {
      const float a = range(r, c), b = range(r, c + 1), d = range(r + 1, c), e = range(r + 1, c + 1);
      if (std::isnan(a) || std::isnan(b) || std::isnan(d) || std::isnan(e)) continue;
      const float lo = std::min({a, b, d, e});
      const float hi = std::max({a, b, d, e});
      const double allowed = std::max({options.discontinuity_min_jump_m,
                                       options.discontinuity_relative_jump * lo, noise_jump});
      if (hi - lo <= allowed) {
        out->quad_ok(r, c) = 1;
      } else {
        out->edges(r, c) = out->edges(r, c + 1) = out->edges(r + 1, c) = out->edges(r + 1, c + 1) = 255;
      }
    }
  }
}

void BoundValidPoints(PreprocessedFrame* out) {
  const ScannerModel& scanner = out->frame.scanner;
  const Pose3& sensor_in_world = out->frame.sensor_in_world;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  int valid = 0;
  for (int r = 0; r < out->range_m.rows; ++r) {
    for (int c = 0; c < out->range_m.cols; ++c) {
      const float range = out->range_m(r, c);
      if (std::isnan(range)) continue;
      const Eigen::Vector3d p_world = sensor_in_world * (scanner.RayForPixel(r, c) * range);
      lo = lo.cwiseMin(p_world);
      hi = hi.cwiseMax(p_world);
      ++valid;
    }
  }
  out->valid_pixels = valid;
  if (valid > 0) {
    out->points_min_world_m = lo;
    out->points_max_world_m = hi;
  }
}

}  // namespace

absl::StatusOr<PreprocessedFrame> PreprocessFrame(RangeFrame frame,
                                                  const PreprocessOptions& options) {
  LOCUS_RETURN_IF_ERROR(ValidateRangeFrame(frame));
  PreprocessedFrame out;
  out.range_m = RangesInMetres(frame, options);
  out.world_in_sensor = frame.sensor_in_world.inverse();
  out.frame = std::move(frame);
  MarkQuads(out.frame, options, &out);
  out.range_pyramid = RangePyramid(out.range_m, out.quad_ok);
  BoundValidPoints(&out);
  return out;
}

}  // namespace locus::core
