#include "core/locus_solver/frame_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace locus::core::solver {
namespace {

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

}  // namespace locus::core::solver
