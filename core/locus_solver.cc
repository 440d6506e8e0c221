#include "core/locus_solver.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::core {
namespace {

constexpr int kMaxRefineIterations = 40;
constexpr double kRefineToleranceM = 1e-5;
// Halvings of the step between a gap and the crossing below it: 1/256 px.
constexpr int kGapBisections = 8;
constexpr double kMinRangeSlope = 1e-3;  // guards the stddev at grazing incidence
// Samples per stretch of line that may be skipped at once (outside the image
// or provably free space): the stretch doubles after each skip and falls
// back to the minimum when it must be sampled. 12 rather than 8: a stretch
// near the surface mostly fails its free-space test, and the noise fit
// takes the samples around the crossing anyway (foothold: 4% fewer
// instructions; the results never depend on it).
constexpr int kMinSkipSamples = 12;
constexpr int kMaxSkipSamples = 128;
// A bilinear sample's point lies within far less than this of the hull of
// its four pixels' points (metres).
constexpr double kAboveValidPointsMarginM = 0.01;
// Samples of a line kept for the noise fit, which reuses those above the
// crossing (a power of two, above noise_fit_half_window's default).
constexpr int kRecentSamples = 16;

// One sample of f(z) = measured range - range of the point on the line.
// No member initializers, so that the search's buffer of recent samples
// costs nothing to set up; LineSample{} is an outside sample.
struct LineSample {
  enum class Kind { kOutside, kInvalid, kValid } kind;
  double f_m;
  double measured_m;  // the interpolated range f_m was taken from
  double row, col;    // where a valid sample lies in the image
};

// What one image says about one cell.
// A KNOWN estimate's error has two parts: the range noise (stddev_m),
// independent from image to image, and the crossing fit's model error
// (systematic_m, a stddev: the surface is not a plane over the fit's
// window), which images seeing the same ground from nearly the same side
// share, so that it does not average away when they are fused.
struct CellEvidence {
  CellLabel label = CellLabel::kUnknown;
  double elevation_m = 0.0;    // KNOWN
  double stddev_m = 0.0;       // KNOWN: the range noise's part
  double upper_bound_m = 0.0;  // OCCLUDED
  double systematic_m = 0.0;   // KNOWN: the fit's model error
};

// Map-frame heights spanned by the corners of a frame's world bounding box
// of valid points; empty (min_m = +infinity, max_m = -infinity) for a
// frame without one.
ElevationBand HeightsOfValidPoints(const PreprocessedFrame& frame, const Pose3& world_in_map) {
  ElevationBand heights{std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  if (frame.valid_pixels == 0) return heights;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? frame.points_max_world_m.x() : frame.points_min_world_m.x(),
                            (corner & 2) ? frame.points_max_world_m.y() : frame.points_min_world_m.y(),
                            (corner & 4) ? frame.points_max_world_m.z() : frame.points_min_world_m.z());
    const double z = (world_in_map * p).z();
    heights.min_m = std::min(heights.min_m, z);
    heights.max_m = std::max(heights.max_m, z);
  }
  return heights;
}

// One frame seen from the map frame: the map-to-sensor transform and the
// frame's interpolable ranges.
class FrameView {
 public:
  FrameView(const PreprocessedFrame& frame, const Pose3& map_in_world,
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
    cols_per_rad_ = scanner.cols / scanner.azimuth_fov_rad;
    rows_per_rad_ = scanner.rows / scanner.elevation_fov_rad;
    col_at_zero_azimuth_ = 0.5 * scanner.cols - 0.5;
    last_row_ = scanner.rows - 1;
    last_col_ = scanner.cols - 1;
    last_quad_row_ = frame.quad_ok.rows - 1;
    last_quad_col_ = frame.quad_ok.cols - 1;
    range_row_floats_ = static_cast<std::ptrdiff_t>(frame.range_m.step1());
    row_at_zero_elevation_ = 0.5 * scanner.rows - 0.5;
    const double half_azimuth_rad = 0.5 * scanner.azimuth_fov_rad * (1.0 - 0.8 / scanner.cols);
    const double half_elevation_rad = 0.5 * scanner.elevation_fov_rad * (1.0 - 0.8 / scanner.rows);
    view_.cos_half_azimuth = std::cos(half_azimuth_rad);
    view_.sin_half_azimuth = std::sin(half_azimuth_rad);
    view_.tan_sq_half_elevation = std::tan(half_elevation_rad) * std::tan(half_elevation_rad);
    const Eigen::Vector3d up = map_in_sensor_.linear().col(2);
    view_.up = up;
    view_.plane_dot_up = {up.x(), view_.sin_half_azimuth * up.x() - view_.cos_half_azimuth * up.y(),
                          view_.sin_half_azimuth * up.x() + view_.cos_half_azimuth * up.y()};
    view_.cone_a = view_.tan_sq_half_elevation * (up.x() * up.x() + up.y() * up.y()) - up.z() * up.z();
    tan_inner_half_azimuth_ = std::tan(0.5 * scanner.azimuth_fov_rad * (1.0 - 3.0 / scanner.cols));
    tan_inner_half_elevation_ = std::tan(0.5 * scanner.elevation_fov_rad * (1.0 - 3.0 / scanner.rows));
  }

  // ScannerModel::Project with the image scales worked out once per frame
  // (the solver's innermost call).
  std::optional<PixelProjection> Project(const Eigen::Vector3d& p) const {
    if (!(p.x() > 0.0)) return std::nullopt;
    const double horizontal_sq = p.x() * p.x() + p.y() * p.y();
    PixelProjection out;
    out.col = col_at_zero_azimuth_ - AtanOfRatio(p.y(), p.x()) * cols_per_rad_;
    out.row = row_at_zero_elevation_ - AtanOfRatio(p.z(), std::sqrt(horizontal_sq)) * rows_per_rad_;
    out.range_m = std::sqrt(horizontal_sq + p.z() * p.z());
    return out;
  }

  // Samples f at height z on the vertical line through (x, y) of the map.
  LineSample Sample(const Eigen::Vector3d& base_sensor, double z_m) const {
    LineSample sample;
    SampleInto(base_sensor, z_m, &sample);
    return sample;
  }

  // Sample, written in place (into the search's buffer of recent samples).
  void SampleInto(const Eigen::Vector3d& base_sensor, double z_m, LineSample* out) const {
    const Eigen::Vector3d p = base_sensor + z_m * map_in_sensor_.linear().col(2);
    const std::optional<PixelProjection> pixel = Project(p);
    // ScannerModel::Contains, with the limits as doubles.
    if (!pixel || !(pixel->row >= 0.0 && pixel->col >= 0.0 && pixel->row <= last_row_ &&
                    pixel->col <= last_col_)) {
      *out = {};
      return;
    }
    const int r = std::min(static_cast<int>(pixel->row), last_quad_row_);
    const int c = std::min(static_cast<int>(pixel->col), last_quad_col_);
    if (!frame_.quad_ok(r, c)) {
      *out = {LineSample::Kind::kInvalid, 0.0, 0.0, 0.0, 0.0};
      return;
    }
    const double u = pixel->col - c, v = pixel->row - r;
    const float* upper = frame_.range_m[r] + c;
    const float* lower = upper + range_row_floats_;
    const double measured = (1 - v) * ((1 - u) * upper[0] + u * upper[1]) +
                            v * ((1 - u) * lower[0] + u * lower[1]);
    out->kind = LineSample::Kind::kValid;
    out->f_m = measured - pixel->range_m;
    out->measured_m = measured;
    out->row = pixel->row;
    out->col = pixel->col;
  }

  // The cell's vertical line, from band top to bottom, newest-first logic
  // of the Locus method for one image.
  // `in_image`: the caller knows the whole line (over the band) lands in
  // the image (HullInImage), so where it enters and leaves need not be
  // worked out.
  CellEvidence SearchLine(const Eigen::Vector2d& xy, const ElevationBand& band,
                          double step_pixels, bool in_image = false) const;

  // What can be said of the whole stretch of line between two samples
  // without sampling it.
  // kOutsideToTheEnd: the stretch and the rest of the line below it down
  // to `line_bottom` (the last sample searched) are outside the image.
  // kCrossesBorder: an end outside the image, the other in it (or behind
  // the sensor), so halving the stretch finds where the line enters.
  enum class Stretch { kMustSample, kCrossesBorder, kOutside, kOutsideToTheEnd, kFreeSpace };
  Stretch ClassifyStretch(const std::optional<PixelProjection>& top,
                          const std::optional<PixelProjection>& bottom,
                          const std::optional<PixelProjection>& line_bottom) const;

  const PreprocessedFrame& frame() const { return frame_; }

  // The samples i in [0, steps] of a line (sensor frame: base + z * up at
  // z = z_top_m - i * dz_m) that may land in the image: a superset, from the
  // field of view widened by a tenth of a pixel. first > last when none may.
  struct SampleSpan {
    int first, last;
  };
  SampleSpan SamplesMayLandInImage(const Eigen::Vector3d& base, double z_top_m, double dz_m,
                                   int steps) const;

  // False when no point of the convex hull of `corners_map` (map frame)
  // can land inside the image: all of them lie behind the sensor, or
  // beyond one side of the field of view (each of those regions is
  // convex, so holding the corners it holds the hull).
  bool MaySeeHull(absl::Span<const Eigen::Vector3d> corners_map) const;

  // True when every point of the convex hull of `corners_map` (map frame)
  // lands in the image a pixel clear of its border: the corners lie in the
  // convex cone x > 0, |y| <= x tan(a), |z| <= x tan(e) (a, e: the
  // outermost pixel centres' angles less a pixel), inside the field of view.
  bool HullInImage(absl::Span<const Eigen::Vector3d> corners_map) const;

 private:
  // `sample_at(i)`: the sample at z = z_top_m - i * dz_m of the line.
  template <typename SampleAt>
  CellEvidence FitCrossing(double z_top_m, double dz_m, int crossing,
                           int half_window, SampleAt&& sample_at) const;
  // FitCrossing's model error (metres, a stddev) over the window's samples
  // j in [lowest, highest] above the crossing.
  template <typename SampleAt>
  static double CurvatureBiasM(int lowest, int highest, double mean_t, double zero_t,
                               double slope_per_step, double dz, int crossing,
                               SampleAt&& sample_at);
  CellEvidence RefineBelowGap(const Eigen::Vector3d& base, double z_invalid, double z_valid,
                              double f_valid) const;
  // Refine's model error (metres of range) at a sensor-frame point.
  double InterpolationErrorM(const Eigen::Vector3d& p_sensor) const;
  CellEvidence Refine(const Eigen::Vector3d& base, double z_below, double f_below, double z_above,
                      double f_above) const;

  const PreprocessedFrame& frame_;
  Pose3 map_in_sensor_;
  double noise_fit_min_stddev_m_;
  int noise_fit_half_window_;
  double noise_fit_half_window_px_;  // noise_fit_half_window_rad in pixels
  double occlusion_margin_sigmas_;
  // Map-frame height above which every valid sample has f > 0.
  double free_above_m_ = std::numeric_limits<double>::infinity();
  double cols_per_rad_ = 0.0, rows_per_rad_ = 0.0;
  double col_at_zero_azimuth_ = 0.0, row_at_zero_elevation_ = 0.0;
  double last_row_ = 0.0, last_col_ = 0.0;  // pixel centres span [0, last]
  int last_quad_row_ = 0, last_quad_col_ = 0;
  std::ptrdiff_t range_row_floats_ = 0;  // range_m's row stride
  // The field of view for SamplesMayLandInImage: the outermost pixel
  // centres' angles a tenth of a pixel further out (as MaySeeHull), far
  // beyond the rounding of Project and of the bounds worked out from them.
  struct WidenedView {
    double cos_half_azimuth = 0.0, sin_half_azimuth = 0.0;
    double tan_sq_half_elevation = 0.0;
    Eigen::Vector3d up = Eigen::Vector3d::Zero();  // the map's z in the sensor frame
    std::array<double, 3> plane_dot_up = {};       // the planes' normals . up
    double cone_a = 0.0;                           // the cone's quadratic in z: z^2 term
  } view_;
  // HullInImage's cone: the tangents of the half angles a pixel inside.
  double tan_inner_half_azimuth_ = 0.0, tan_inner_half_elevation_ = 0.0;
};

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
  const ScannerModel& scanner = frame_.frame.scanner;
  // The outermost pixel centres' angles, a tenth of a pixel further out.
  const double half_azimuth_rad = 0.5 * scanner.azimuth_fov_rad * (1.0 - 0.8 / scanner.cols);
  const double half_elevation_rad = 0.5 * scanner.elevation_fov_rad * (1.0 - 0.8 / scanner.rows);
  const double cos_a = std::cos(half_azimuth_rad), sin_a = std::sin(half_azimuth_rad);
  const double tan_e = std::tan(half_elevation_rad);
  bool all_behind = true, all_left = true, all_right = true, all_above = true, all_below = true;
  for (const Eigen::Vector3d& corner : corners_map) {
    const Eigen::Vector3d p = map_in_sensor_ * corner;
    const double horizontal = std::sqrt(p.x() * p.x() + p.y() * p.y());
    all_behind = all_behind && p.x() <= 0.0;
    all_left = all_left && p.y() * cos_a - p.x() * sin_a > 0.0;
    all_right = all_right && p.y() * cos_a + p.x() * sin_a < 0.0;
    all_above = all_above && p.z() > tan_e * horizontal;
    all_below = all_below && p.z() < -tan_e * horizontal;
  }
  return !(all_behind || all_left || all_right || all_above || all_below);
}

bool FrameView::HullInImage(absl::Span<const Eigen::Vector3d> corners_map) const {
  for (const Eigen::Vector3d& corner : corners_map) {
    const Eigen::Vector3d p = map_in_sensor_ * corner;
    if (!(p.x() > 0.0 && std::abs(p.y()) <= p.x() * tan_inner_half_azimuth_ &&
          std::abs(p.z()) <= p.x() * tan_inner_half_elevation_)) {
      return false;
    }
  }
  return true;
}

FrameView::SampleSpan FrameView::SamplesMayLandInImage(const Eigen::Vector3d& base,
                                                        double z_top_m, double dz_m,
                                                        int steps) const {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double z_lo = -kInfinity, z_hi = kInfinity;
  // A point in the image lies in front of the sensor and inside the
  // azimuth wedge: normal . p(z) >= 0 for three planes through the sensor,
  // each a half-line of z (normal . up is the frame's).
  const std::array<double, 3> at_zero = {
      base.x(), view_.sin_half_azimuth * base.x() - view_.cos_half_azimuth * base.y(),
      view_.sin_half_azimuth * base.x() + view_.cos_half_azimuth * base.y()};
  for (int k = 0; k < 3; ++k) {
    const double per_m = view_.plane_dot_up[k];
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
  const double a = view_.cone_a;
  if (a < 0.0) {
    const Eigen::Vector3d& up = view_.up;
    const double t_sq = view_.tan_sq_half_elevation;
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
  const int last = static_cast<int>(std::clamp((z_top_m - z_lo) / dz_m + 1.0, 0.0, steps_d + 1.0)) + 1;
  return {std::max(first, 0), std::min(last, steps)};
}

CellEvidence FrameView::SearchLine(const Eigen::Vector2d& xy, const ElevationBand& band,
                                   double step_pixels, bool in_image) const {
  const Eigen::Vector3d base = map_in_sensor_ * Eigen::Vector3d(xy.x(), xy.y(), 0.0);
  const Eigen::Vector3d up = map_in_sensor_.linear().col(2);
  // The line's point at height z moves d / (d^2 + (z - z_near)^2) radians
  // per metre in the image (d: the sensor's distance to the line, z_near:
  // the height of the line's point closest to it), fastest at the searched
  // height nearest z_near; stepping by the fastest motion over the heights
  // searched, from band.min_m up to `search_top_m`, keeps samples at most
  // step_pixels apart there.
  const double z_near_m = -base.dot(up);
  const double line_distance_m = (base + z_near_m * up).norm();
  if (line_distance_m < 1e-3) return {};  // a line (nearly) through the sensor
  const double step_rad = step_pixels * frame_.frame.scanner.PixelAngleRad();
  const auto step_m_below = [&](double search_top_m) {
    const double z_fastest_m =
        std::clamp(z_near_m, band.min_m, std::max(band.min_m, search_top_m));
    const double offset_m = z_fastest_m - z_near_m;
    return step_rad * (line_distance_m + offset_m * offset_m / line_distance_m);
  };
  const auto steps_of = [&](double step_m) {
    return std::max(1, static_cast<int>(std::ceil((band.max_m - band.min_m) / step_m)));
  };
  // When the search starts below the band's top (see below), its first sample
  // lies less than a step above free_above_m_; that step is at most the one
  // for free_above_m_, and shrinks as the top it is worked out for rises,
  // so one worked out for free_above_m_ plus that step covers the start.
  const bool may_start_below_top = free_above_m_ < band.max_m;
  int steps = steps_of(step_m_below(
      may_start_below_top
          ? std::min(band.max_m, free_above_m_ + step_m_below(free_above_m_))
          : band.max_m));
  double dz = (band.max_m - band.min_m) / steps;

  bool have_free_space = false;  // a valid sample above the surface
  bool gap_since_free = false;   // invalid pixels since that sample
  double z_free = 0.0, f_free = 0.0;
  // The latest gap of invalid pixels between two valid samples above the
  // surface: the lower sample's height, and the higher's (a bound).
  double z_below_gap = std::numeric_limits<double>::infinity();
  double z_above_gap = 0.0;
  int skip = kMinSkipSamples;
  int sample_until = -1;  // samples up to here are taken one by one
  const auto project = [&](int i) { return Project(base + (band.max_m - i * dz) * up); };
  // The latest samples, by index, for the noise fit.
  std::array<LineSample, kRecentSamples> recent;
  std::array<int, kRecentSamples> recent_index;
  recent_index.fill(std::numeric_limits<int>::min());
  // Returns a reference into the buffer (a copy stalls on the sample just
  // written): it holds until a sample kRecentSamples away is taken.
  const auto sample_at = [&](int i) -> const LineSample& {
    const int slot = i & (kRecentSamples - 1);
    if (recent_index[slot] != i) {
      SampleInto(base, band.max_m - i * dz, &recent[slot]);
      recent_index[slot] = i;
    }
    return recent[slot];
  };
  // Start below the band's top where the frame has nothing above: the
  // search state after a valid sample above the surface, or one outside
  // the image, does not depend on the samples before it.
  int i = 0;
  if (may_start_below_top) {
    const int first = std::min(steps, static_cast<int>((band.max_m - free_above_m_) / dz));
    if (sample_at(first).kind != LineSample::Kind::kInvalid) {
      i = first;
    } else {
      // The search starts at the band's top after all: step for all of it.
      steps = steps_of(step_m_below(band.max_m));
      dz = (band.max_m - band.min_m) / steps;
      recent_index.fill(std::numeric_limits<int>::min());
    }
  }
  // From the start, samples outside the image change nothing: begin at the
  // first that may land in it. Below the last, the line says nothing.
  const SampleSpan in_view =
      in_image ? SampleSpan{0, steps} : SamplesMayLandInImage(base, band.max_m, dz, steps);
  if (in_view.first > in_view.last) return {};
  const int last = in_view.last;
  if (in_view.first > i) {
    // The line enters the image within a sample or two of the first:
    // sampling them costs less than halving stretches across the border.
    i = in_view.first;
    sample_until = std::min(last, i + 2);
  }
  // The top of the next stretch is the bottom of the last one proved, or
  // the top of the one that failed: project it once.
  int top_index = -1;
  std::optional<PixelProjection> top;
  bool line_bottom_known = false;
  std::optional<PixelProjection> line_bottom;
  while (i <= last) {
    while (i > sample_until && i < last) {
      skip = std::min(skip, last - i);  // the last stretch ends at the last sample
      if (top_index != i) {
        top = project(i);
        top_index = i;
      }
      const std::optional<PixelProjection> bottom = project(i + skip);
      if (!line_bottom_known) {
        line_bottom = project(last);
        line_bottom_known = true;
      }
      const Stretch stretch = ClassifyStretch(top, bottom, line_bottom);
      if (stretch == Stretch::kOutsideToTheEnd) return {};
      // Inside the image stretches shorter than kMinSkipSamples cost more
      // to classify than to sample; across its border they save the
      // samples outside.
      const int min_skip = stretch == Stretch::kCrossesBorder ? 1 : kMinSkipSamples;
      if (stretch == Stretch::kMustSample || stretch == Stretch::kCrossesBorder) {
        if (skip <= min_skip) {
          sample_until = i + skip;
          break;
        }
        skip /= 2;
        continue;
      }
      // A free stretch ends on a valid sample above the surface, which the
      // loop then takes as usual.
      if (stretch == Stretch::kOutside) have_free_space = false;
      if (stretch == Stretch::kFreeSpace && gap_since_free) {
        // Its first sample is the first valid one below the gap: recorded
        // as if taken, so that the gap does not depend on how the line was
        // cut into stretches.
        z_below_gap = band.max_m - i * dz;
        z_above_gap = z_free;
        gap_since_free = false;
      }
      i += skip;
      top = bottom;
      top_index = i;
      skip = std::min(2 * skip, kMaxSkipSamples);
    }
    if (i > last) break;
    const double z = band.max_m - i * dz;
    const LineSample& s = sample_at(i);
    ++i;
    if (s.kind == LineSample::Kind::kOutside) {
      have_free_space = false;
      continue;
    }
    if (s.kind == LineSample::Kind::kInvalid) {
      gap_since_free = have_free_space;
      continue;
    }
    if (s.f_m > 0.0) {
      if (gap_since_free) {
        z_below_gap = z;
        z_above_gap = z_free;
      }
      have_free_space = true;
      gap_since_free = false;
      z_free = z;
      f_free = s.f_m;
      continue;
    }
    if (!have_free_space) return {};  // the band's top is already hidden
    const bool noisy = frame_.frame.conversion.EstimateRangeStddevM() >= noise_fit_min_stddev_m_;
    if (gap_since_free) {
      // The sign change straddles invalid quads: an occluding edge, unless
      // the surface lies in the valid quads just below the gap (a crest,
      // the ground far behind it above the gap), as a bracket of its own.
      if (!noisy) {
        const CellEvidence below_gap = RefineBelowGap(base, z + dz, z, s.f_m);
        if (below_gap.label == CellLabel::kKnown) return below_gap;
      }
      return {CellLabel::kOccluded, 0.0, 0.0, z_free};
    }
    if (noisy) {
      // A noisy crossing no line fits is no surface (most often a jump the
      // edge detector missed), and its free-space sample is too noisy to
      // bound one: this image says nothing of the cell.
      const CellEvidence fitted =
          FitCrossing(band.max_m, dz, i - 1, noise_fit_half_window_, sample_at);
      // Just below an occluding edge the line lies behind the near surface
      // and noise can put f > 0 there: a surface the noise cannot place
      // clearly below the gap may be that edge, which bounds the cell.
      if (fitted.label == CellLabel::kKnown &&
          fitted.elevation_m + occlusion_margin_sigmas_ * fitted.stddev_m >= z_below_gap) {
        return {CellLabel::kOccluded, 0.0, 0.0, z_above_gap};
      }
      return fitted;
    }
    return Refine(base, z, s.f_m, z_free, f_free);
  }
  return {};
}

// With noisy ranges the first sign change comes early (a negative noise
// sample ends the search), so the surface is where a line fitted over the
// valid samples around the crossing meets zero. The line is fitted to
//   g = f / measured range = 1 - (range of the point) / (measured range),
// not to f: seen from the sensor, a plane n.x = d meets the ray through a
// point p at the range |p| d / (n.p), so g = 1 - n.p / d is linear in the
// point's height, while f curves (f = |p| (d / n.p - 1)). A line fitted to f
// misses its zero by about -f'' w^2 / (3 f') over a window of half-height w:
// 3-5 mm on the ground 5-8 m away, below the truth in every frame, which
// fusing frames cannot average away (issue 12).
template <typename SampleAt>
CellEvidence FrameView::FitCrossing(double z_top_m, double dz,
                                    int crossing, int half_window, SampleAt&& sample_at) const {
  const double z_below = z_top_m - crossing * dz;
  // Ground that bends bends g too, more the wider the view angle the
  // window spans (centimetres over +-8 pixels of a 64-pixel, 60 degree
  // image): the window ends where its samples' image lies more than
  // noise_fit_half_window_rad from the crossing's, however long the step.
  const LineSample at_crossing = sample_at(crossing);
  const double max_offset_sq_px = noise_fit_half_window_px_ * noise_fit_half_window_px_;
  double n = 0.0, sum_t = 0.0, sum_g = 0.0, sum_tt = 0.0, sum_tg = 0.0, sum_gg = 0.0;
  // j counts samples upwards from the crossing.
  const auto take = [&](int j) {
    const LineSample& s = sample_at(crossing - j);
    if (s.kind != LineSample::Kind::kValid) return false;
    const double d_row = s.row - at_crossing.row, d_col = s.col - at_crossing.col;
    if (d_row * d_row + d_col * d_col > max_offset_sq_px) return false;
    const double g = s.f_m / s.measured_m;
    n += 1.0;
    sum_t += j;
    sum_g += g;
    sum_tt += static_cast<double>(j) * j;
    sum_tg += j * g;
    sum_gg += g * g;
    return true;
  };
  int lowest = 0, highest = 0;
  while (lowest > -half_window && take(lowest)) --lowest;
  while (highest < half_window && take(highest + 1)) ++highest;
  ++lowest;
  const double s_tt = sum_tt - sum_t * sum_t / n;
  if (n < 4.0 || s_tt <= 0.0) return {};
  const double slope_per_step = (sum_tg - sum_t * sum_g / n) / s_tt;
  if (!(slope_per_step > 0.0)) return {};
  const double mean_t = sum_t / n;
  const double zero_t = mean_t - (sum_g / n) / slope_per_step;
  if (zero_t < -half_window || zero_t > half_window) return {};
  // Neighbouring samples share pixels through the interpolation: the
  // independent measurements are the pixels the window's image spans.
  const LineSample top = sample_at(crossing - highest), bottom = sample_at(crossing - lowest);
  const double pixels_spanned = std::sqrt((top.row - bottom.row) * (top.row - bottom.row) +
                                          (top.col - bottom.col) * (top.col - bottom.col));
  const double independent = std::clamp(pixels_spanned, 1.0, n);
  const double slope = slope_per_step / dz;
  // Residuals well above the sensor's noise mean the window straddles more
  // than one surface (an edge the preprocessing missed): say so in sigma.
  const double residual_ss = std::max(0.0, sum_gg - sum_g * sum_g / n - slope_per_step * slope_per_step * s_tt);
  const double residual_sigma = n > 2.0 ? std::sqrt(residual_ss / (n - 2.0)) : 0.0;
  // The range noise in g: measured ranges across the window differ by far
  // less than the noise scales with them.
  const double sigma_g = std::max(
      frame_.frame.conversion.EstimateRangeStddevM() / at_crossing.measured_m, residual_sigma);
  const double variance =
      sigma_g * sigma_g / (slope * slope) *
      (1.0 / independent + (n / independent) * (zero_t - mean_t) * (zero_t - mean_t) / s_tt);
  return {CellLabel::kKnown, z_below + zero_t * dz, std::sqrt(variance), 0.0,
          CurvatureBiasM(lowest, highest, mean_t, zero_t, slope_per_step, dz, crossing,
                         sample_at)};
}

// The crossing fit's model error: a surface that curves over the window
// bends g, and the line's zero then lies c p2(u0) / b steps from the
// surface (b: the line's slope, c: the coefficient of the quadratic p2(u)
// orthogonal to the line over the window, u0: the zero, u the samples'
// offsets from their mean). Its size is the error's stddev, noise and all:
// one image cannot tell a bend below its noise from none, and the images
// that fuse share the bend, so their fused estimate cannot either.
template <typename SampleAt>
double FrameView::CurvatureBiasM(int lowest, int highest, double mean_t, double zero_t,
                                 double slope_per_step, double dz, int crossing,
                                 SampleAt&& sample_at) {
  double n = 0.0, sum_uu = 0.0, sum_uuu = 0.0;
  for (int j = lowest; j <= highest; ++j) {
    const double u = j - mean_t;
    n += 1.0;
    sum_uu += u * u;
    sum_uuu += u * u * u;
  }
  const double alpha = sum_uuu / sum_uu, beta = sum_uu / n;
  const auto p2 = [alpha, beta](double u) { return u * u - alpha * u - beta; };
  double sum_pp = 0.0, sum_pg = 0.0;
  for (int j = lowest; j <= highest; ++j) {
    const LineSample& s = sample_at(crossing - j);
    const double p = p2(j - mean_t);
    sum_pp += p * p;
    sum_pg += p * (s.f_m / s.measured_m);
  }
  if (!(sum_pp > 0.0)) return 0.0;
  return std::abs(sum_pg / sum_pp * p2(zero_t - mean_t) / slope_per_step) * dz;
}

// The valid sample nearest below a gap: bisects between `z_invalid` (in
// the gap) and `z_valid` (below it, f <= 0); KNOWN by Refine when f > 0
// there, so that the surface lies inside valid quads, UNKNOWN otherwise.
CellEvidence FrameView::RefineBelowGap(const Eigen::Vector3d& base, double z_invalid,
                                       double z_valid, double f_valid) const {
  double z_top = z_valid, f_top = f_valid;
  for (int i = 0; i < kGapBisections; ++i) {
    const double z = 0.5 * (z_invalid + z_top);
    const LineSample s = Sample(base, z);
    if (s.kind != LineSample::Kind::kValid) {
      z_invalid = z;
    } else {
      z_top = z;
      f_top = s.f_m;
      if (f_top > 0.0) return Refine(base, z_valid, f_valid, z_top, f_top);
    }
  }
  return {};
}

// Illinois regula falsi on the bracket [z_below, z_above] where f changes
// sign; a sample off the valid quads means the bracket straddles an edge.
CellEvidence FrameView::Refine(const Eigen::Vector3d& base, double z_below, double f_below,
                               double z_above, double f_above) const {
  const double slope = (f_above - f_below) / (z_above - z_below);
  double lo = z_below, f_lo = f_below, hi = z_above, f_hi = f_above;
  int retained_side = 0;
  for (int i = 0; i < kMaxRefineIterations && hi - lo > kRefineToleranceM; ++i) {
    const double z = lo + (hi - lo) * f_lo / (f_lo - f_hi);
    const LineSample s = Sample(base, z);
    if (s.kind != LineSample::Kind::kValid) return {CellLabel::kOccluded, 0.0, 0.0, z_above};
    if (s.f_m > 0.0) {
      hi = z;
      f_hi = s.f_m;
      if (retained_side == -1) f_lo *= 0.5;
      retained_side = -1;
    } else {
      lo = z;
      f_lo = s.f_m;
      if (retained_side == 1) f_hi *= 0.5;
      retained_side = 1;
    }
    if (f_lo == 0.0) break;
  }
  const double z = f_lo == 0.0 ? lo : lo + (hi - lo) * f_lo / (f_lo - f_hi);
  const double per_slope = 1.0 / std::max(std::abs(slope), kMinRangeSlope);
  const double stddev = frame_.frame.conversion.EstimateRangeStddevM() * per_slope;
  return {CellLabel::kKnown, z, stddev, 0.0,
          InterpolationErrorM(base + z * map_in_sensor_.linear().col(2)) * per_slope};
}

// Bilinear interpolation between pixels that see a bent surface (a crease
// through the quad) misses it by up to h^2 |r''| / 8 for pixel spacing h:
// the largest second difference of range at the quad's corners, along rows
// and columns, over 8 (metres of range). Images that fuse see the crease
// from nearby poses, so this error is shared like the fit's.
double FrameView::InterpolationErrorM(const Eigen::Vector3d& p_sensor) const {
  const std::optional<PixelProjection> pixel = Project(p_sensor);
  if (!pixel) return 0.0;
  const int r0 = std::clamp(static_cast<int>(pixel->row), 0, last_quad_row_);
  const int c0 = std::clamp(static_cast<int>(pixel->col), 0, last_quad_col_);
  const cv::Mat1f& range = frame_.range_m;
  double largest = 0.0;
  const auto second_difference = [&](int r, int c, int dr, int dc) {
    if (r - dr < 0 || c - dc < 0 || r + dr >= range.rows || c + dc >= range.cols) return;
    const double d = range(r - dr, c - dc) - 2.0 * range(r, c) + range(r + dr, c + dc);
    if (std::isfinite(d)) largest = std::max(largest, std::abs(d));
  };
  for (int r = r0; r <= r0 + 1; ++r) {
    for (int c = c0; c <= c0 + 1; ++c) {
      second_difference(r, c, 1, 0);
      second_difference(r, c, 0, 1);
    }
  }
  return largest / 8.0;
}

// The band spanned by the frames' valid points, in the map frame.
std::optional<ElevationBand> BandFromFrames(absl::Span<const PreprocessedFrame* const> frames,
                                            const Pose3& map_in_world, double margin_m) {
  const Pose3 world_in_map = map_in_world.inverse();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PreprocessedFrame* frame : frames) {
    const ElevationBand heights = HeightsOfValidPoints(*frame, world_in_map);
    lo = std::min(lo, heights.min_m);
    hi = std::max(hi, heights.max_m);
  }
  if (!(lo <= hi)) return std::nullopt;
  return ElevationBand{lo - margin_m, hi + margin_m};
}

// Whether the world-frame footprint of a vertical line can meet a frame's
// valid points at all (cheap rejection before sampling).
bool LineMayMeetFrame(const PreprocessedFrame& frame, const Pose3& map_in_world,
                      const Eigen::Vector2d& xy, const ElevationBand& band, double slack_m) {
  const Eigen::Vector3d top = map_in_world * Eigen::Vector3d(xy.x(), xy.y(), band.max_m);
  const Eigen::Vector3d bottom = map_in_world * Eigen::Vector3d(xy.x(), xy.y(), band.min_m);
  const Eigen::Vector2d lo = top.head<2>().cwiseMin(bottom.head<2>()).array() - slack_m;
  const Eigen::Vector2d hi = top.head<2>().cwiseMax(bottom.head<2>()).array() + slack_m;
  return frame.valid_pixels > 0 && (lo.array() <= frame.points_max_world_m.head<2>().array()).all() &&
         (hi.array() >= frame.points_min_world_m.head<2>().array()).all();
}

// The frames that may say something of some cell of a tile of the grid
// (kTileCells x kTileCells cells), newest first, so that on a large map
// each cell tries only the few frames that can see it. A frame is left out
// of a tile when the tile's column of space over the band is outside its
// field of view, or its world footprint misses the frame's valid points
// (LineMayMeetFrame for every cell at once).
class TileCandidates {
 public:
  static constexpr int kTileCells = 16;

  // The corners of the box holding tile (tile_row, tile_col)'s lines: its
  // cell centres' x-y span over the band (map frame).
  static std::array<Eigen::Vector3d, 8> ColumnCorners(const GridGeometry& grid,
                                                      const ElevationBand& band, int tile_row,
                                                      int tile_col) {
    const Eigen::Vector2d lo = grid.CellCenter(tile_row * kTileCells, tile_col * kTileCells);
    const Eigen::Vector2d hi =
        grid.CellCenter(std::min(grid.rows, (tile_row + 1) * kTileCells) - 1,
                        std::min(grid.cols, (tile_col + 1) * kTileCells) - 1);
    std::array<Eigen::Vector3d, 8> corners;
    for (int k = 0; k < 8; ++k) {
      corners[k] = Eigen::Vector3d((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                                   (k & 4) ? band.max_m : band.min_m);
    }
    return corners;
  }

  TileCandidates(const GridGeometry& grid, const ElevationBand& band, const Pose3& map_in_world,
                 const std::vector<FrameView>& views)
      : tile_cols_((grid.cols + kTileCells - 1) / kTileCells) {
    const int tile_rows = (grid.rows + kTileCells - 1) / kTileCells;
    tiles_.resize(static_cast<std::size_t>(tile_rows) * tile_cols_);
    const double slack_m = grid.resolution_m;
    for (int tr = 0; tr < tile_rows; ++tr) {
      for (int tc = 0; tc < tile_cols_; ++tc) {
        const std::array<Eigen::Vector3d, 8> corners = ColumnCorners(grid, band, tr, tc);
        Eigen::Vector2d world_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
        Eigen::Vector2d world_hi = -world_lo;
        for (int k = 0; k < 8; ++k) {
          const Eigen::Vector2d world = (map_in_world * corners[k]).head<2>();
          world_lo = world_lo.cwiseMin(world);
          world_hi = world_hi.cwiseMax(world);
        }
        world_lo.array() -= slack_m;
        world_hi.array() += slack_m;
        std::vector<int>& candidates = tiles_[static_cast<std::size_t>(tr) * tile_cols_ + tc];
        for (std::size_t k = 0; k < views.size(); ++k) {
          const PreprocessedFrame& frame = views[k].frame();
          if (frame.valid_pixels == 0 ||
              (world_lo.array() > frame.points_max_world_m.head<2>().array()).any() ||
              (world_hi.array() < frame.points_min_world_m.head<2>().array()).any() ||
              !views[k].MaySeeHull(corners)) {
            continue;
          }
          candidates.push_back(static_cast<int>(k));
        }
      }
    }
  }

  const std::vector<int>& ForCell(int row, int col) const {
    return tiles_[static_cast<std::size_t>(row / kTileCells) * tile_cols_ + col / kTileCells];
  }

 private:
  int tile_cols_;
  std::vector<std::vector<int>> tiles_;
};

// Combines what the images say about one cell, newest first. KNOWN beats
// OCCLUDED; OCCLUDED keeps the tightest bound.
class CellFusion {
 public:
  // False once the answer cannot change (the newest policy has a KNOWN).
  bool WantsMore(MapPolicy policy) const { return policy == MapPolicy::kFused || weight_ == 0.0; }

  void Add(const CellEvidence& evidence) {
    if (evidence.label == CellLabel::kOccluded) {
      upper_bound_m_ = std::min(upper_bound_m_, evidence.upper_bound_m);
      return;
    }
    const double noise_variance = evidence.stddev_m * evidence.stddev_m;
    const double variance = noise_variance + evidence.systematic_m * evidence.systematic_m;
    if (weight_ > 0.0) {
      // The newer estimate wins a conflict: an older image that disagrees
      // saw a scene that has changed (a moved leg, a shifted rock).
      const double gate = kFusionGateSigmas * std::sqrt(variance + Variance());
      if (std::abs(evidence.elevation_m - weighted_sum_m_ / weight_) > gate) return;
    }
    const double weight = 1.0 / variance;
    weight_ += weight;
    weighted_sum_m_ += weight * evidence.elevation_m;
    weighted_noise_sq_ += weight * weight * noise_variance;
    weighted_systematic_m_ += weight * evidence.systematic_m;
  }

  void WriteTo(std::size_t index, ElevationMap* map) const {
    if (weight_ > 0.0) {
      map->label[index] = static_cast<uint8_t>(CellLabel::kKnown);
      map->elevation_m[index] = static_cast<float>(weighted_sum_m_ / weight_);
      map->stddev_m[index] = static_cast<float>(std::sqrt(Variance()));
    } else if (std::isfinite(upper_bound_m_)) {
      map->label[index] = static_cast<uint8_t>(CellLabel::kOccluded);
      map->upper_bound_m[index] = static_cast<float>(upper_bound_m_);
    }
  }

 private:
  // The weighted mean's variance. The images' range noise is independent;
  // their fits' model errors are taken as shared (images that fuse see the
  // cell from nearby poses, so their windows bend alike): they add as
  // stddevs, and do not average down with the noise.
  double Variance() const {
    const double systematic_m = weighted_systematic_m_ / weight_;
    return weighted_noise_sq_ / (weight_ * weight_) + systematic_m * systematic_m;
  }

  static constexpr double kFusionGateSigmas = 3.0;
  // Over the images fused, weights w = 1 / (noise^2 + systematic^2):
  double weight_ = 0.0;                 // sum of w
  double weighted_sum_m_ = 0.0;         // sum of w elevation
  double weighted_noise_sq_ = 0.0;      // sum of w^2 noise^2
  double weighted_systematic_m_ = 0.0;  // sum of w systematic
  double upper_bound_m_ = std::numeric_limits<double>::infinity();
};

// Labels the cells of a tile from every view of a batch, each newest first.
struct CellSolver {
  const MapSpec& spec;
  const GridGeometry& grid;
  const ElevationBand& band;
  const std::vector<FrameView>& views;
  const LocusSolverOptions& options;

  // Every cell of one tile of the grid (TileCandidates::kTileCells square,
  // cut to the grid), frame by frame rather than cell by cell: one frame's
  // pixels stay in cache over the tile's lines. Each cell still takes the
  // frames newest first, adding to what older batches left in `cells`
  // (one per grid cell).
  void SolveTile(int tile_row, int tile_col, const TileCandidates& candidates,
                 const std::vector<uint8_t>& inside, std::vector<CellFusion>* cells,
                 std::vector<uint8_t>* frame_used) const {
    const int row0 = tile_row * TileCandidates::kTileCells;
    const int col0 = tile_col * TileCandidates::kTileCells;
    const int rows = std::min(grid.rows - row0, TileCandidates::kTileCells);
    const int cols = std::min(grid.cols - col0, TileCandidates::kTileCells);
    int wanting = rows * cols;  // cells whose answer may still change
    const std::array<Eigen::Vector3d, 8> corners =
        TileCandidates::ColumnCorners(grid, band, tile_row, tile_col);
    for (const int k : candidates.ForCell(row0, col0)) {
      if (wanting == 0) break;
      wanting = 0;
      const bool in_image = views[k].HullInImage(corners);
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
          const std::size_t index = grid.Index(row0 + r, col0 + c);
          CellFusion& fusion = (*cells)[index];
          if (!inside[index] || !fusion.WantsMore(spec.policy)) continue;
          ++wanting;
          const Eigen::Vector2d xy = grid.CellCenter(row0 + r, col0 + c);
          if (!LineMayMeetFrame(views[k].frame(), spec.map_in_world, xy, band, grid.resolution_m)) {
            continue;
          }
          const CellEvidence evidence =
              views[k].SearchLine(xy, band, options.step_pixels, in_image);
          if (evidence.label == CellLabel::kUnknown) continue;
          (*frame_used)[k] = 1;
          fusion.Add(evidence);
        }
      }
    }
  }
};

// Worker threads for a map: spawning costs more than small maps take.
int ThreadsFor(int requested, std::size_t cells) {
  constexpr std::size_t kCellsPerThread = 20'000;
  const int available = requested > 0 ? requested
                                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp<std::size_t>(cells / kCellsPerThread, 1, available));
}

}  // namespace

absl::Status ValidateElevationBand(const ElevationBand& band, absl::string_view field) {
  const double min_m = band.min_m, max_m = band.max_m;
  if (!(std::abs(min_m) <= kMaxCoordinateM && std::abs(max_m) <= kMaxCoordinateM && min_m < max_m &&
        max_m - min_m <= kMaxBandSpanM)) {
    return FieldError(field, absl::StrCat("min_m and max_m must be within +-", kMaxCoordinateM,
                                          " m with min_m < max_m <= min_m + ", kMaxBandSpanM,
                                          " m, got [", min_m, ", ", max_m, "]"));
  }
  return absl::OkStatus();
}

absl::Status ValidateMapSpec(const MapSpec& spec) {
  LOCUS_RETURN_IF_ERROR(ValidatePolygon(spec.polygon, "polygon"));
  LOCUS_RETURN_IF_ERROR(
      CheckFieldInRange(spec.resolution_m, kMinResolutionM, kMaxResolutionM, "m", "resolution_m"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(spec.map_in_world, "pose_in_world"));
  if (spec.band) LOCUS_RETURN_IF_ERROR(ValidateElevationBand(*spec.band, "band"));
  if (spec.max_images < 0) return FieldError("max_images", "must be >= 0");
  return absl::OkStatus();
}

struct LocusMapAccumulator::State {
  MapSpec spec;  // its band set
  LocusSolverOptions options;
  GridGeometry grid;
  ElevationMap map;
  std::vector<uint8_t> inside;    // per grid cell: in the polygon
  std::vector<CellFusion> cells;  // per grid cell
  int frames_added = 0;
  std::chrono::steady_clock::duration compute_time{};
};

LocusMapAccumulator::LocusMapAccumulator(std::unique_ptr<State> state) : state_(std::move(state)) {}
LocusMapAccumulator::LocusMapAccumulator(LocusMapAccumulator&&) noexcept = default;
LocusMapAccumulator& LocusMapAccumulator::operator=(LocusMapAccumulator&&) noexcept = default;
LocusMapAccumulator::~LocusMapAccumulator() = default;

absl::StatusOr<LocusMapAccumulator> LocusMapAccumulator::Create(const MapSpec& spec,
                                                                const LocusSolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  LOCUS_RETURN_IF_ERROR(ValidateMapSpec(spec));
  if (!spec.band) {
    return absl::InvalidArgumentError(
        "band: a map built batch by batch needs its band (the default spans every frame)");
  }
  auto state = std::make_unique<State>();
  LOCUS_ASSIGN_OR_RETURN(state->grid,
                         GridCoveringPolygon(spec.polygon, spec.resolution_m, options.max_cells));
  state->spec = spec;
  state->options = options;
  state->map = ElevationMap::AllUnknown(state->grid, spec.map_in_world);
  state->inside = RasterizePolygon(spec.polygon, state->grid);
  state->cells.resize(state->grid.size());
  // Laying out a large grid takes a while: ask once before any frame too.
  if (options.cancellation) LOCUS_RETURN_IF_ERROR(options.cancellation());
  state->compute_time = std::chrono::steady_clock::now() - start;
  return LocusMapAccumulator(std::move(state));
}

absl::Status LocusMapAccumulator::Add(
    absl::Span<const PreprocessedFrame* const> frames_newest_first) {
  const auto start = std::chrono::steady_clock::now();
  State& state = *state_;
  absl::Span<const PreprocessedFrame* const> frames = frames_newest_first;
  if (state.spec.max_images > 0) {
    frames = frames.subspan(
        0, std::min<std::size_t>(frames.size(), state.spec.max_images - state.frames_added));
  }
  state.frames_added += static_cast<int>(frames.size());
  const GridGeometry& grid = state.grid;
  const ElevationBand& band = *state.spec.band;
  std::vector<FrameView> views;
  views.reserve(frames.size());
  for (const PreprocessedFrame* frame : frames) {
    views.emplace_back(*frame, state.spec.map_in_world, state.options);
  }
  const CellSolver cell_solver{state.spec, grid, band, views, state.options};
  const TileCandidates candidates(grid, band, state.spec.map_in_world, views);
  const int threads = ThreadsFor(state.options.threads, grid.size());
  std::vector<std::vector<uint8_t>> frame_used(threads, std::vector<uint8_t>(views.size(), 0));
  const int tile_rows = (grid.rows + TileCandidates::kTileCells - 1) / TileCandidates::kTileCells;
  const int tile_cols = (grid.cols + TileCandidates::kTileCells - 1) / TileCandidates::kTileCells;
  // Workers take the next tile as they finish one: tiles differ in cost
  // and the machine's cores in what else they run.
  std::atomic<int> next_tile{0};
  std::vector<absl::Status> stopped(threads);
  std::atomic<bool> any_stopped{false};
  const LocusSolverOptions& options = state.options;
  const auto solve_tiles = [&](int worker) {
    for (int tile = next_tile++; tile < tile_rows * tile_cols; tile = next_tile++) {
      if (any_stopped.load(std::memory_order_relaxed)) return;
      if (options.cancellation) {
        stopped[worker] = options.cancellation();
        if (!stopped[worker].ok()) {
          any_stopped = true;
          return;
        }
      }
      cell_solver.SolveTile(tile / tile_cols, tile % tile_cols, candidates, state.inside,
                            &state.cells, &frame_used[worker]);
    }
  };
  std::vector<std::thread> workers;
  for (int worker = 1; worker < threads; ++worker) workers.emplace_back(solve_tiles, worker);
  solve_tiles(0);
  for (std::thread& worker : workers) worker.join();
  for (const absl::Status& status : stopped) {
    if (!status.ok()) return status;
  }
  for (std::size_t k = 0; k < views.size(); ++k) {
    state.map.stats.subimages_used +=
        std::any_of(frame_used.begin(), frame_used.end(),
                    [k](const std::vector<uint8_t>& used) { return used[k] != 0; });
  }
  state.compute_time += std::chrono::steady_clock::now() - start;
  return absl::OkStatus();
}

bool LocusMapAccumulator::Settled() const {
  const State& state = *state_;
  if (state.spec.max_images > 0 && state.frames_added >= state.spec.max_images) return true;
  for (std::size_t index = 0; index < state.cells.size(); ++index) {
    if (state.inside[index] && state.cells[index].WantsMore(state.spec.policy)) return false;
  }
  return true;
}

int LocusMapAccumulator::frames_added() const { return state_->frames_added; }

ElevationMap LocusMapAccumulator::Finish() && {
  const auto start = std::chrono::steady_clock::now();
  State& state = *state_;
  ElevationMap map = std::move(state.map);
  for (std::size_t index = 0; index < state.cells.size(); ++index) {
    if (state.inside[index]) state.cells[index].WriteTo(index, &map);
  }
  map.stats.images_examined = state.frames_added;
  map.CountLabels();
  map.stats.compute_ms = std::chrono::duration<double, std::milli>(
                             state.compute_time + (std::chrono::steady_clock::now() - start))
                             .count();
  state_.reset();
  return map;
}

absl::StatusOr<ElevationMap> LocusSolver::Solve(
    const MapSpec& spec, absl::Span<const PreprocessedFrame* const> frames_newest_first) const {
  const auto start = std::chrono::steady_clock::now();
  LOCUS_RETURN_IF_ERROR(ValidateMapSpec(spec));
  absl::Span<const PreprocessedFrame* const> frames = frames_newest_first;
  if (spec.max_images > 0 && frames.size() > static_cast<std::size_t>(spec.max_images)) {
    frames = frames.subspan(0, spec.max_images);
  }
  MapSpec resolved = spec;
  if (!resolved.band) {
    resolved.band = BandFromFrames(frames, spec.map_in_world, options_.band_margin_m);
  }
  ElevationMap map;
  if (resolved.band) {
    LOCUS_ASSIGN_OR_RETURN(LocusMapAccumulator accumulator,
                           LocusMapAccumulator::Create(resolved, options_));
    LOCUS_RETURN_IF_ERROR(accumulator.Add(frames));
    map = std::move(accumulator).Finish();
  } else {
    // No frame has a valid point: nothing to search.
    LOCUS_ASSIGN_OR_RETURN(
        const GridGeometry grid,
        GridCoveringPolygon(spec.polygon, spec.resolution_m, options_.max_cells));
    if (options_.cancellation) LOCUS_RETURN_IF_ERROR(options_.cancellation());
    map = ElevationMap::AllUnknown(grid, spec.map_in_world);
    map.stats.images_examined = static_cast<int>(frames.size());
    map.CountLabels();
  }
  map.stats.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace locus::core
