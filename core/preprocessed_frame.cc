#include "core/preprocessed_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/status_macros.h"

namespace locus::core {
namespace {

constexpr float kInvalid = std::numeric_limits<float>::quiet_NaN();

cv::Mat1f RangesInMetres(const RangeFrame& frame, const PreprocessOptions& options,
                         cv::Mat1b* invalid_reason, int* no_return) {
  cv::Mat1f range_m(frame.scanner.rows, frame.scanner.cols);
  const uint16_t min_reflectance = std::max<uint16_t>(options.min_reflectance, 1);
  int missing = 0;
  // Branch-free per pixel (it vectorises); `invalid_reason` starts all zero.
  const uint8_t no_return_reason = static_cast<uint8_t>(PixelRejection::kNoReturn);
  for (int r = 0; r < range_m.rows; ++r) {
    float* out = range_m[r];
    uint8_t* reason = (*invalid_reason)[r];
    const std::size_t row_start = static_cast<std::size_t>(r) * range_m.cols;
    const uint16_t* counts = frame.range_counts.data() + row_start;
    const uint16_t* reflectance = frame.reflectance.data() + row_start;
    for (int c = 0; c < range_m.cols; ++c) {
      const bool returned = reflectance[c] >= min_reflectance;
      const float metres = static_cast<float>(frame.conversion.MetresFromCounts(counts[c]));
      out[c] = returned ? metres : kInvalid;
      reason[c] = returned ? reason[c] : no_return_reason;
      missing += !returned;
    }
  }
  *no_return = missing;
  return range_m;
}

// A quad is usable when its four pixels are valid, none lies on a Canny
// edge, and their spread stays below what one surface can produce between
// neighbouring pixels (the safety net: a step that Canny's non-maximum
// suppression placed a pixel away, or a smooth but steep ramp).
void MarkQuads(const RangeFrame& frame, const PreprocessOptions& options, PreprocessedFrame* out) {
  const cv::Mat1f& range = out->range_m;
  const cv::Mat1b canny = out->edges.clone();
  out->quad_ok = cv::Mat1b::zeros(range.rows - 1, range.cols - 1);
  const double noise_jump = options.discontinuity_noise_sigmas * frame.conversion.range_stddev_m;
  const double jump_floor = std::max(options.discontinuity_min_jump_m, noise_jump);
  int spread_only = 0;
  for (int r = 0; r + 1 < range.rows; ++r) {
    const float* top = range[r];
    const float* bottom = range[r + 1];
    const uint8_t* edge_top = canny[r];
    const uint8_t* edge_bottom = canny[r + 1];
    uint8_t* ok = out->quad_ok[r];
    for (int c = 0; c + 1 < range.cols; ++c) {
      const float a = top[c], b = top[c + 1], d = bottom[c], e = bottom[c + 1];
      if (std::isnan(a) || std::isnan(b) || std::isnan(d) || std::isnan(e)) continue;
      const bool on_edge = edge_top[c] | edge_top[c + 1] | edge_bottom[c] | edge_bottom[c + 1];
      const float lo = std::min({a, b, d, e});
      const float hi = std::max({a, b, d, e});
      const double allowed = std::max(options.discontinuity_relative_jump * lo, jump_floor);
      if (hi - lo > allowed) {
        out->edges(r, c) = out->edges(r, c + 1) = out->edges(r + 1, c) = out->edges(r + 1, c + 1) =
            255;
        spread_only += !on_edge;
      } else if (!on_edge) {
        ok[c] = 1;
      }
    }
  }
  out->stats.quads_rejected_by_spread = spread_only;
}

void BoundValidPoints(PreprocessedFrame* out) {
  const ScannerModel& scanner = out->frame.scanner;
  const Pose3& sensor_in_world = out->frame.sensor_in_world;
  const ScannerRays rays = scanner.Rays();
  const Eigen::Matrix3d rotation = sensor_in_world.linear();
  const Eigen::Vector3d origin = sensor_in_world.translation();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo_x = kInf, lo_y = kInf, lo_z = kInf, hi_x = -kInf, hi_y = -kInf, hi_z = -kInf;
  int valid = 0;
  for (int r = 0; r < out->range_m.rows; ++r) {
    const float* row = out->range_m[r];
    for (int c = 0; c < out->range_m.cols; ++c) {
      const float range = row[c];
      if (std::isnan(range)) continue;
      const Eigen::Vector3d p_sensor = rays.PointAt(r, c, range);
      const Eigen::Vector3d p_world = rotation * p_sensor + origin;
      // Scalars in registers: Eigen's cwiseMin/Max kept the bounds on the
      // stack, a store-load chain through every pixel. Same values.
      lo_x = std::min(lo_x, p_world.x());
      lo_y = std::min(lo_y, p_world.y());
      lo_z = std::min(lo_z, p_world.z());
      hi_x = std::max(hi_x, p_world.x());
      hi_y = std::max(hi_y, p_world.y());
      hi_z = std::max(hi_z, p_world.z());
      ++valid;
    }
  }
  const Eigen::Vector3d lo(lo_x, lo_y, lo_z);
  const Eigen::Vector3d hi(hi_x, hi_y, hi_z);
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
  out.invalid_reason = cv::Mat1b::zeros(frame.scanner.rows, frame.scanner.cols);
  PreprocessStats& stats = out.stats;
  out.range_m = RangesInMetres(frame, options, &out.invalid_reason, &stats.no_return);
  LOCUS_ASSIGN_OR_RETURN(
      stats.known_region_defects,
      CorrectKnownRegionDefects(options.known_region_defects, &out.range_m, &out.invalid_reason));
  stats.low_reflectance = RejectLowReflectance(options.low_reflectance, frame.reflectance,
                                               &out.range_m, &out.invalid_reason);
  stats.beyond_ambiguity =
      RejectBeyondAmbiguity(options.ambiguity_interval, frame, &out.range_m, &out.invalid_reason);
  stats.robot_legs = RejectLegs(options.legs, frame, &out.range_m, &out.invalid_reason);
  stats.mixed_pixels = RejectMixedPixels(options.mixed_pixels, frame.conversion.range_stddev_m,
                                         &out.range_m, &out.invalid_reason);
  out.edges = DetectRangeEdges(options.range_edges, out.range_m, frame.conversion.range_stddev_m);
  stats.edge_pixels = cv::countNonZero(out.edges);
  out.world_in_sensor = frame.sensor_in_world.inverse();
  out.frame = std::move(frame);
  MarkQuads(out.frame, options, &out);
  out.range_pyramid = RangePyramid(out.range_m, out.quad_ok);
  BoundValidPoints(&out);
  return out;
}

}  // namespace locus::core
