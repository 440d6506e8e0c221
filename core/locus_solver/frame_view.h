#ifndef LOCUS_CORE_LOCUS_SOLVER_FRAME_VIEW_H_
#define LOCUS_CORE_LOCUS_SOLVER_FRAME_VIEW_H_

// One frame seen from a map: where a point of the map lands in the image,
// the samples of f along a cell's vertical line, and the bounds that spare
// the search samples (line_bounds.cc), the line search (line_search.cc)
// and the crossing fit (crossing_fit.h) that build on them.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>

#include "Eigen/Core"
#include "absl/types/span.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "core/scanner_model.h"

namespace locus::core::solver {

// One sample of f(z) = measured range - range of the point on the line, as
// the line search and the noise fit take them (FrameView::SampleFour, in
// float). No member initializers, so that the search's buffer of recent
// samples costs nothing to set up; LineSample{} is an outside sample.
struct LineSample {
  float f_m;
  float measured_m;  // the interpolated range f_m was taken from
  float g;           // f_m / measured_m, the noise fit's variable
  float row;         // where a valid sample lies in the image
  float col;
  enum class Kind : int32_t { kOutside, kInvalid, kValid } kind;
};

// A sample of f in double, for the regula falsi's refinement of a bracket
// to 1e-5 m (FrameView::Sample).
struct PointSample {
  LineSample::Kind kind;
  double f_m;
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
  // UNKNOWN: the line met the frame's valid pixels all the same (hidden
  // from the band's top down, or free space down to its bottom): the frame
  // had the cell in view and could not place it (CellFusion::CountLook).
  bool looked = false;
};

// Map-frame heights spanned by the corners of a frame's world bounding box
// of valid points; empty (min_m = +infinity, max_m = -infinity) for a
// frame without one.
ElevationBand HeightsOfValidPoints(const PreprocessedFrame& frame, const Pose3& world_in_map);

// The world x-y box of a cell's vertical line over a band, widened by a
// slack on every side.
struct LineBox {
  Eigen::Vector2d lo, hi;
  // Whether it meets the x-y box [min_xy, max_xy], which must not be
  // empty (callers rule out a frame without valid points once, not for
  // every line).
  bool Meets(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy) const {
    return (lo.array() <= max_xy.array()).all() && (hi.array() >= min_xy.array()).all();
  }
};
LineBox LineWorldBox(const Pose3& map_in_world, const Eigen::Vector2d& xy,
                     const ElevationBand& band, double slack_m);

// Whether the world-frame footprint of a vertical line can meet a frame's
// valid points at all: its LineWorldBox meets theirs (cheap rejection
// before sampling; line_bounds.cc).
bool LineMayMeetFrame(const PreprocessedFrame& frame, const Pose3& map_in_world,
                      const Eigen::Vector2d& xy, const ElevationBand& band, double slack_m);

class FrameView {
 public:
  FrameView(const PreprocessedFrame& frame, const Pose3& map_in_world,
            const LocusSolverOptions& options);

  // ScannerModel::Project with the image scales worked out once per frame
  // (the solver's innermost call).
  std::optional<PixelProjection> Project(const Eigen::Vector3d& p) const {
    return scales_.Project(p);
  }

  // Samples f at height z on the vertical line through (x, y) of the map
  // (`base_sensor`: its point at height 0, sensor frame).
  PointSample Sample(const Eigen::Vector3d& base_sensor, double z_m) const {
    const Eigen::Vector3d p = base_sensor + z_m * map_in_sensor_.linear().col(2);
    const std::optional<PixelProjection> pixel = Project(p);
    // ScannerModel::Contains, with the limits as doubles.
    if (!pixel || !(pixel->row >= 0.0 && pixel->col >= 0.0 && pixel->row <= last_row_ &&
                    pixel->col <= last_col_)) {
      return {LineSample::Kind::kOutside, 0.0};
    }
    const int r = std::min(static_cast<int>(pixel->row), last_quad_row_);
    const int c = std::min(static_cast<int>(pixel->col), last_quad_col_);
    if (!quad_ok_[r * quad_ok_row_bytes_ + c]) return {LineSample::Kind::kInvalid, 0.0};
    const double u = pixel->col - c, v = pixel->row - r;
    const float* upper = range_m_ + r * range_row_floats_ + c;
    const float* lower = upper + range_row_floats_;
    const double measured =
        (1 - v) * ((1 - u) * upper[0] + u * upper[1]) + v * ((1 - u) * lower[0] + u * lower[1]);
    return {LineSample::Kind::kValid, measured - pixel->range_m};
  }

  // A line's samples' points in float, sensor frame: sample i lies at
  // top + i * step (top: the point at z_top_m, in double then rounded;
  // step: -dz_m up). Rounding the top and the offset separately keeps the
  // error a few 1e-7 of the top's distance from the sensor plus of the
  // offset, wherever the map frame's origin lies.
  struct FloatLine {
    alignas(16) float top[4];  // x, y, z, unused
    alignas(16) float step[4];
  };
  FloatLine LineInFloat(const Eigen::Vector3d& base, double z_top_m, double dz_m) const;

  // The samples i in [first, first + 4) of a line, as Sample takes them but
  // in float, four at a time (PixelScales::ProjectFour), into
  // ring[i & ring_mask]: the line search's and the noise fit's samples,
  // most of a map's time. A sample's value depends on its index alone, not
  // on the four it was taken with.
  void SampleFour(const FloatLine& line, int first, LineSample* ring, int ring_mask) const;

  // The cell's vertical line, from band top to bottom, newest-first logic
  // of the Locus method for one image.
  // `in_image`: the caller knows the whole line (over the band) lands in
  // the image (HullInImage), so where it enters and leaves need not be
  // worked out.
  // `near_start` (optional, kept from line to line of one frame): whether
  // the last line searched met its surface within a stretch of where its
  // search started, so that this one samples from its start rather than
  // first testing a stretch that then most likely fails (neighbouring
  // lines meet the ground alike). Only the cost depends on it, never the
  // evidence.
  CellEvidence SearchLine(const Eigen::Vector2d& xy, const ElevationBand& band, double step_pixels,
                          bool in_image = false, bool* near_start = nullptr) const;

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
  // `across_gap`: the window skips invalid samples, and the fit stands only
  // when samples above and below the gap lie on one line (crossing_fit.h).
  template <typename SampleAt>
  CellEvidence FitCrossing(double z_top_m, double dz_m, int crossing, int half_window,
                           SampleAt&& sample_at, bool across_gap = false) const;
  // FitCrossing's model error (metres, a stddev) over the window's samples
  // j in [lowest, highest] above the crossing (the valid ones, `across_gap`).
  template <typename SampleAt>
  static double CurvatureBiasM(int lowest, int highest, double mean_t, double zero_t,
                               double slope_per_step, double dz, int crossing, SampleAt&& sample_at,
                               bool across_gap);
  // The search's state where a valid sample first has f <= 0 (below
  // the top of the band, above the crossing: see SearchLine).
  struct Crossing {
    double z_m, f_m;  // the sample with f <= 0, at index `index` of the line
    int index;
    double dz_m, z_top_m;
    double z_free_m, f_free_m;            // the valid sample above the surface before it
    bool gap_since_free;                  // invalid quads between the two
    double z_below_gap_m, z_above_gap_m;  // the latest gap above the surface
  };
  // What the image says of the cell given its first crossing.
  template <typename SampleAt>
  CellEvidence EvidenceAtCrossing(const Eigen::Vector3d& base, const Crossing& crossing,
                                  SampleAt&& sample_at) const;
  CellEvidence RefineBelowGap(const Eigen::Vector3d& base, double z_invalid, double z_valid,
                              double f_valid) const;
  template <typename SampleAt>
  CellEvidence FitBelowGap(const Crossing& crossing, SampleAt&& sample_at) const;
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
  PixelScales scales_;
  double last_row_ = 0.0, last_col_ = 0.0;  // pixel centres span [0, last]
  int last_quad_row_ = 0, last_quad_col_ = 0;
  // The frame's images as pointers and strides: a sample reads them
  // without going through the frame's cv::Mat headers, which the compiler
  // would reload after each store into a sample.
  const uint8_t* quad_ok_ = nullptr;
  std::ptrdiff_t quad_ok_row_bytes_ = 0;
  const float* range_m_ = nullptr;
  std::ptrdiff_t range_row_floats_ = 0;  // range_m's row stride
  // The field of view for MaySeeHull and SamplesMayLandInImage: the
  // outermost pixel centres' angles a tenth of a pixel further out, far
  // beyond the rounding of Project and of the bounds worked out from them.
  ViewCone view_;
  // ...and SamplesMayLandInImage's line against it, worked out per frame.
  struct LineAgainstView {
    double tan_sq_half_elevation = 0.0;
    Eigen::Vector3d up = Eigen::Vector3d::Zero();  // the map's z in the sensor frame
    std::array<double, 3> plane_dot_up = {};       // the planes' normals . up
    double cone_a = 0.0;                           // the cone's quadratic in z: z^2 term
  } line_view_;
  // HullInImage's: a pixel inside the outermost pixel centres.
  ViewCone inner_view_;
};

}  // namespace locus::core::solver

#endif  // LOCUS_CORE_LOCUS_SOLVER_FRAME_VIEW_H_
