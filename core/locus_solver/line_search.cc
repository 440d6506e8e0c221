// The Locus method's search of one image along one cell's vertical line
// (FrameView::SearchLine): from the band's top down, stretches the bounds
// prove empty or free are skipped, the rest sampled, and the first sign
// change of f below free space decides the cell (EvidenceAtCrossing),
// refined by regula falsi (Refine) or, in a noisy image, fitted
// (crossing_fit.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "core/locus_solver/crossing_fit.h"
#include "core/locus_solver/frame_view.h"

namespace locus::core::solver {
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
// Samples of a line kept for the noise fit, which reuses those above the
// crossing (a power of two, above twice noise_fit_half_window's default
// plus the three more a SampleFour may take).
constexpr int kRecentSamples = 32;

// Noisy frames fit through a gap below free space (FitBelowGap) only up to
// this range noise: well below the smallest step the edge detector keeps
// (RangeEdgeOptions::min_jump_m, 10 cm), so that the fit's residuals can
// tell an occluding edge from one surface. At 10 cm of noise the fits
// through gaps made 72% of the obstacle course's truly hidden cells KNOWN
// wrongly (locus_ltm_eval).
constexpr double kMaxGapFitNoiseM = 0.03;

// How finely a line is sampled. The line's point at height z moves
// d / (d^2 + (z - z_near)^2) radians per metre in the image (d: the
// sensor's distance to the line, z_near: the height of the line's point
// closest to it), fastest at the searched height nearest z_near; stepping
// by the fastest motion over the heights searched, from band.min_m up to
// `search_top_m`, keeps samples at most step_rad apart there.
class LineStepping {
 public:
  // `base`, `up`: the line's point at height 0 and its direction, in the
  // sensor frame.
  LineStepping(const Eigen::Vector3d& base, const Eigen::Vector3d& up, const ElevationBand& band,
               double step_rad)
      : band_(band),
        step_rad_(step_rad),
        z_near_m_(-base.dot(up)),
        line_distance_m_((base + z_near_m_ * up).norm()) {}

  // A line (nearly) through the sensor, which no step suits.
  bool ThroughSensor() const { return line_distance_m_ < 1e-3; }

  // The step (metres) for a search of the heights [band.min_m, search_top_m].
  double StepM(double search_top_m) const {
    const double z_fastest_m =
        std::clamp(z_near_m_, band_.min_m, std::max(band_.min_m, search_top_m));
    const double offset_m = z_fastest_m - z_near_m_;
    return step_rad_ * (line_distance_m_ + offset_m * offset_m / line_distance_m_);
  }

  // Steps over the whole band at StepM(search_top_m) or finer.
  int StepsBelow(double search_top_m) const {
    // ceil of a positive quotient, inline: without SSE4.1 std::ceil is a
    // call into libm, once or twice on every line.
    const double steps = (band_.max_m - band_.min_m) / StepM(search_top_m);
    const int truncated = static_cast<int>(steps);
    return std::max(1, truncated + (truncated < steps ? 1 : 0));
  }

 private:
  const ElevationBand& band_;
  double step_rad_, z_near_m_, line_distance_m_;
};

// UNKNOWN, and whether the line met valid pixels on the way.
CellEvidence Unplaced(bool looked) {
  CellEvidence evidence;
  evidence.looked = looked;
  return evidence;
}

}  // namespace

// The noisy counterpart of RefineBelowGap, for a crossing right below a gap:
// a surface the fit places clearly (occlusion_margin_sigmas) below the free
// space above the gap, fitted across the gap (one surface seen through it),
// or else below the gap's last invalid sample by the samples below it alone.
template <typename SampleAt>
CellEvidence FrameView::FitBelowGap(const Crossing& c, SampleAt&& sample_at) const {
  const auto clearly_below = [this](const CellEvidence& e, double z_m) {
    return e.label == CellLabel::kKnown &&
           e.elevation_m + occlusion_margin_sigmas_ * e.stddev_m < z_m;
  };
  const CellEvidence across = FitCrossing(c.z_top_m, c.dz_m, c.index, noise_fit_half_window_,
                                          sample_at, /*across_gap=*/true);
  if (clearly_below(across, c.z_free_m)) return across;
  const CellEvidence below =
      FitCrossing(c.z_top_m, c.dz_m, c.index, noise_fit_half_window_, sample_at);
  if (clearly_below(below, c.z_m + c.dz_m)) return below;
  return {};
}

// The first valid sample with f <= 0 below free space: a surface (refined,
// or fitted in a noisy image), or, across a gap of invalid quads, an
// occluding edge bounding the cell.
template <typename SampleAt>
CellEvidence FrameView::EvidenceAtCrossing(const Eigen::Vector3d& base, const Crossing& c,
                                           SampleAt&& sample_at) const {
  const bool noisy = frame_.frame.conversion.EstimateRangeStddevM() >= noise_fit_min_stddev_m_;
  if (c.gap_since_free) {
    // The sign change straddles invalid quads: an occluding edge, unless
    // the surface lies in the valid quads just below the gap (a crest,
    // the ground far behind it above the gap), as a bracket of its own.
    if (!noisy) {
      const CellEvidence below_gap = RefineBelowGap(base, c.z_m + c.dz_m, c.z_m, c.f_m);
      if (below_gap.label == CellLabel::kKnown) return below_gap;
    } else if (frame_.frame.conversion.EstimateRangeStddevM() <= kMaxGapFitNoiseM) {
      const CellEvidence fitted = FitBelowGap(c, sample_at);
      if (fitted.label == CellLabel::kKnown) return WithSharedFitShare(fitted);
    }
    return {CellLabel::kOccluded, 0.0, 0.0, c.z_free_m};
  }
  if (noisy) {
    // A noisy crossing no line fits is no surface (most often a jump the
    // edge detector missed), and its free-space sample is too noisy to
    // bound one: this image says nothing of the cell.
    const CellEvidence fitted =
        FitCrossing(c.z_top_m, c.dz_m, c.index, noise_fit_half_window_, sample_at);
    // Just below an occluding edge the line lies behind the near surface
    // and noise can put f > 0 there: a surface the noise cannot place
    // clearly below the gap may be that edge, which bounds the cell.
    if (fitted.label == CellLabel::kKnown &&
        fitted.elevation_m + occlusion_margin_sigmas_ * fitted.stddev_m >= c.z_below_gap_m) {
      return {CellLabel::kOccluded, 0.0, 0.0, c.z_above_gap_m};
    }
    return WithSharedFitShare(fitted);
  }
  return Refine(base, c.z_m, c.f_m, c.z_free_m, c.f_free_m);
}

CellEvidence FrameView::SearchLine(const Eigen::Vector2d& xy, const ElevationBand& band,
                                   double step_pixels, bool in_image, bool* near_start) const {
  bool unused_near_start = false;
  bool& near = near_start != nullptr ? *near_start : unused_near_start;
  const bool sample_from_start = near;
  near = false;
  const Eigen::Vector3d base = map_in_sensor_ * Eigen::Vector3d(xy.x(), xy.y(), 0.0);
  const Eigen::Vector3d up = map_in_sensor_.linear().col(2);
  const LineStepping stepping(base, up, band, step_pixels * frame_.frame.scanner.PixelAngleRad());
  if (stepping.ThroughSensor()) return {};
  // When the search starts below the band's top (see below), its first sample
  // lies less than a step above free_above_m_; that step is at most the one
  // for free_above_m_, and shrinks as the top it is worked out for rises,
  // so one worked out for free_above_m_ plus that step covers the start.
  const bool may_start_below_top = free_above_m_ < band.max_m;
  int steps = stepping.StepsBelow(
      may_start_below_top ? std::min(band.max_m, free_above_m_ + stepping.StepM(free_above_m_))
                          : band.max_m);
  double dz = (band.max_m - band.min_m) / steps;

  bool met_valid = false;        // any valid sample (CellEvidence::looked)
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
  FloatLine line = LineInFloat(base, band.max_m, dz);
  // Returns a reference into the buffer (a copy stalls on the sample just
  // written): it holds until a sample kRecentSamples - 3 away is taken.
  // Samples are taken four at a time, those below the one asked for, or,
  // when the search is going up (the noise fit above its crossing), above.
  const auto sample_at = [&](int i) -> const LineSample& {
    constexpr int kMask = kRecentSamples - 1;
    const int slot = i & kMask;
    if (recent_index[slot] != i) {
      const int first = recent_index[(i + 1) & kMask] == i + 1 ? i - 3 : i;
      SampleFour(line, first, recent.data(), kMask);
      for (int k = first; k < first + 4; ++k) recent_index[k & kMask] = k;
    }
    return recent[slot];
  };
  // Start below the band's top where the frame has nothing above: the
  // search state after a valid sample above the surface, or one outside
  // the image, does not depend on the samples before it.
  int i = 0;
  if (may_start_below_top) {
    // In double first: a band far thinner than its distance to the
    // frame's free height puts that many steps beyond an int.
    const double steps_to_free = (band.max_m - free_above_m_) / dz;
    const int first = steps_to_free < steps ? static_cast<int>(steps_to_free) : steps;
    if (sample_at(first).kind != LineSample::Kind::kInvalid) {
      i = first;
    } else {
      // The search starts at the band's top after all: step for all of it.
      steps = stepping.StepsBelow(band.max_m);
      dz = (band.max_m - band.min_m) / steps;
      recent_index.fill(std::numeric_limits<int>::min());
      line = LineInFloat(base, band.max_m, dz);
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
  } else if (sample_from_start) {
    sample_until = std::min(last, i + kMinSkipSamples);
  }
  const int start = i;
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
      if (stretch == Stretch::kOutsideToTheEnd) return Unplaced(met_valid);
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
      if (stretch == Stretch::kFreeSpace) met_valid = true;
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
    met_valid = true;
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
    if (!have_free_space) return Unplaced(true);  // the band's top is already hidden
    near = i - 1 - start < kMinSkipSamples;
    return EvidenceAtCrossing(base,
                              Crossing{z, s.f_m, i - 1, dz, band.max_m, z_free, f_free,
                                       gap_since_free, z_below_gap, z_above_gap},
                              sample_at);
  }
  return Unplaced(met_valid);
}

// The valid sample nearest below a gap: bisects between `z_invalid` (in
// the gap) and `z_valid` (below it, f <= 0); KNOWN by Refine when f > 0
// there, so that the surface lies inside valid quads, UNKNOWN otherwise.
CellEvidence FrameView::RefineBelowGap(const Eigen::Vector3d& base, double z_invalid,
                                       double z_valid, double f_valid) const {
  double z_top = z_valid, f_top = f_valid;
  for (int i = 0; i < kGapBisections; ++i) {
    const double z = 0.5 * (z_invalid + z_top);
    const PointSample s = Sample(base, z);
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
    const PointSample s = Sample(base, z);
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

}  // namespace locus::core::solver
