// The bounds that cull samples, lines and frames before any is sampled:
// the stretch of a line that cannot be behind the surface or in the image
// (ClassifyStretch), the samples of a line that may land in the image
// (SamplesMayLandInImage), a tile's column of space against the field of
// view (MaySeeHull, HullInImage), a line against a frame's valid points
// (LineMayMeetFrame). None changes a map: each only leaves out what would
// have said nothing.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/locus_solver/frame_view.h"

namespace locus::core::solver {

FrameView::Stretch FrameView::ClassifyStretch(
    const std::optional<PixelProjection>& top, const std::optional<PixelProjection>& bottom,
    const std::optional<PixelProjection>& line_bottom) const {
  const ScannerModel& scanner = frame_.frame.scanner;
  if (!top || !bottom) return Stretch::kCrossesBorder;
  // Leaving the image: the column moves monotonically, so one beyond a
  // side and moving away stays beyond it. The row has at most one
  // extremum, so a row below the image and growing, with the line's bottom
  // below it too, stays below down to there (a dip back in would take a
  // second extremum).
  const double last_row = scanner.rows - 1;
  const double last_col = scanner.cols - 1;
  if ((top->col < 0 && bottom->col <= top->col) ||
      (top->col > last_col && bottom->col >= top->col) ||
      (top->row > last_row && bottom->row > top->row && line_bottom &&
       line_bottom->row > last_row)) {
    return Stretch::kOutsideToTheEnd;
  }
  // Azimuth is monotonic along a line and elevation has at most one
  // maximum, so both ends left or right of the image, or both above it,
  // put the whole stretch outside.
  if ((top->col < 0 && bottom->col < 0) || (top->col > last_col && bottom->col > last_col) ||
      (top->row < 0 && bottom->row < 0)) {
    return Stretch::kOutside;
  }
  if (!scanner.Contains(top->row, top->col) || !scanner.Contains(bottom->row, bottom->col)) {
    return Stretch::kCrossesBorder;
  }
  // The range of a point on a line segment peaks at an end; if it stays
  // below every interpolable range the stretch images, f > 0 throughout.
  // Samples interpolate in the quads whose top-left corners lie between the
  // ends' (column monotonic; one row up for the elevation's maximum).
  const int row0 = static_cast<int>(std::min(top->row, bottom->row)) - 1;
  const int row1 = static_cast<int>(std::max(top->row, bottom->row));
  const int col0 = static_cast<int>(std::min(top->col, bottom->col));
  const int col1 = static_cast<int>(std::max(top->col, bottom->col));
  const double farthest = std::max(top->range_m, bottom->range_m);
  return frame_.range_pyramid.InterpolableBeyond(farthest, row0, col0, row1, col1)
             ? Stretch::kFreeSpace
             : Stretch::kMustSample;
}

bool FrameView::MaySeeHull(absl::Span<const Eigen::Vector3d> corners_map) const {
  bool all_behind = true, all_left = true, all_right = true, all_above = true, all_below = true;
  for (const Eigen::Vector3d& corner : corners_map) {
    const Eigen::Vector3d p = map_in_sensor_ * corner;
    all_behind = all_behind && view_.Behind(p);
    all_left = all_left && view_.LeftOf(p);
    all_right = all_right && view_.RightOf(p);
    all_above = all_above && view_.Above(p);
    all_below = all_below && view_.Below(p);
  }
  return !(all_behind || all_left || all_right || all_above || all_below);
}

bool FrameView::HullInImage(absl::Span<const Eigen::Vector3d> corners_map) const {
  for (const Eigen::Vector3d& corner : corners_map) {
    const Eigen::Vector3d p = map_in_sensor_ * corner;
    if (!inner_view_.PyramidHolds(p)) return false;
  }
  return true;
}

FrameView::SampleSpan FrameView::SamplesMayLandInImage(const Eigen::Vector3d& base, double z_top_m,
                                                       double dz_m, int steps) const {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double z_lo = -kInfinity, z_hi = kInfinity;
  // A point in the image lies in front of the sensor and inside the
  // azimuth wedge: normal . p(z) >= 0 for three planes through the sensor,
  // each a half-line of z (normal . up is the frame's).
  const std::array<double, 3> at_zero = {
      base.x(), view_.sin_half_azimuth * base.x() - view_.cos_half_azimuth * base.y(),
      view_.sin_half_azimuth * base.x() + view_.cos_half_azimuth * base.y()};
  for (int k = 0; k < 3; ++k) {
    const double per_m = line_view_.plane_dot_up[k];
    if (per_m > 0.0) {
      z_lo = std::max(z_lo, -at_zero[k] / per_m);
    } else if (per_m < 0.0) {
      z_hi = std::min(z_hi, -at_zero[k] / per_m);
    } else if (at_zero[k] < 0.0) {
      return {1, 0};
    }
  }
  // ...and inside the elevation cone, q(z) = t^2 (x^2 + y^2) - z^2 >= 0
  // (t: the tangent of the half elevation). A line steeper than the cone
  // (a < 0) is inside it only between the roots; a shallower one may be on
  // both sides of them, which the bound leaves alone.
  const double a = line_view_.cone_a;
  if (a < 0.0) {
    const Eigen::Vector3d& up = line_view_.up;
    const double t_sq = line_view_.tan_sq_half_elevation;
    const double b = 2.0 * (t_sq * (base.x() * up.x() + base.y() * up.y()) - base.z() * up.z());
    const double c = t_sq * (base.x() * base.x() + base.y() * base.y()) - base.z() * base.z();
    const double discriminant = b * b - 4.0 * a * c;
    if (discriminant < 0.0) return {1, 0};
    // The roots without cancellation.
    const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
    const double root_1 = q / a;
    const double root_2 = q != 0.0 ? c / q : root_1;
    z_lo = std::max(z_lo, std::min(root_1, root_2));
    z_hi = std::min(z_hi, std::max(root_1, root_2));
  }
  if (z_lo > z_hi) return {1, 0};
  if (!(z_lo <= z_hi)) return {0, steps};  // NaN: no bound
  // Sample indices, clamped while doubles, truncated where non-negative
  // (floor), one sample more on each side.
  const double steps_d = steps;
  const int first = static_cast<int>(std::clamp((z_top_m - z_hi) / dz_m, 0.0, steps_d + 1.0)) - 1;
  const int last =
      static_cast<int>(std::clamp((z_top_m - z_lo) / dz_m + 1.0, 0.0, steps_d + 1.0)) + 1;
  return {std::max(first, 0), std::min(last, steps)};
}

LineBox LineWorldBox(const Pose3& map_in_world, const Eigen::Vector2d& xy,
                     const ElevationBand& band, double slack_m) {
  const Eigen::Vector3d top = map_in_world * Eigen::Vector3d(xy.x(), xy.y(), band.max_m);
  const Eigen::Vector3d bottom = map_in_world * Eigen::Vector3d(xy.x(), xy.y(), band.min_m);
  return LineBox{top.head<2>().cwiseMin(bottom.head<2>()).array() - slack_m,
                 top.head<2>().cwiseMax(bottom.head<2>()).array() + slack_m};
}

bool LineMayMeetFrame(const PreprocessedFrame& frame, const Pose3& map_in_world,
                      const Eigen::Vector2d& xy, const ElevationBand& band, double slack_m) {
  return frame.valid_pixels > 0 &&
         LineWorldBox(map_in_world, xy, band, slack_m)
             .Meets(frame.points_min_world_m.head<2>(), frame.points_max_world_m.head<2>());
}

}  // namespace locus::core::solver
