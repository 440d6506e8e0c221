#ifndef LOCUS_CORE_LOCUS_SOLVER_CROSSING_FIT_H_
#define LOCUS_CORE_LOCUS_SOLVER_CROSSING_FIT_H_

// The crossing fit of noisy frames (FrameView::FitCrossing) and its model
// error: templates over the line search's sample buffer, so included by
// line_search.cc alone.

#include <algorithm>
#include <cmath>

#include "core/locus_solver/frame_view.h"

namespace locus::core::solver {

// The share of the fit's noise variance that the frames fused share (issue
// 12). The window spans ground along the view ray (at grazing incidence
// several times its height), and the frames of a walk look along nearly the
// same ray: ground that departs from the fitted line below the noise is the
// same ground in every frame, and grows with range and incidence like the
// fit's stddev. Measured on Hinwil read 3x steeper at 2 cm noise
// (locus_ltm_eval): fused RMS 3.5 mm against newest 4.1 mm over about 10
// frames, i.e. a share near 0.7; with 0.85, 0.79% of the fused KNOWN cells
// lie beyond 3 stddevs after 25 frames (4.73% with none, 1.05% with 0.7).
inline constexpr double kSharedFitShare = 0.85;

// A fitted estimate with kSharedFitShare of its noise variance moved into
// its systematic part, which fusing does not average down (cell_fusion.h);
// its total variance is the same.
inline CellEvidence WithSharedFitShare(CellEvidence fitted) {
  const double noise_variance = fitted.stddev_m * fitted.stddev_m;
  fitted.stddev_m = std::sqrt((1.0 - kSharedFitShare) * noise_variance);
  fitted.systematic_m =
      std::sqrt(fitted.systematic_m * fitted.systematic_m + kSharedFitShare * noise_variance);
  return fitted;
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
//
// Across a gap (the first valid sample below free space lies below invalid
// ones: grazing ground whose quads the spread test refused, or noise the edge
// detector took for a step), the window skips the invalid samples, and the
// fit stands only when at least kMinSamplesAboveGap valid samples above the
// gap join it with residuals the range noise explains: one surface seen
// through the gap. An occluding edge puts far ground above the gap and the
// near surface below it, whose g differ by more than the noise. (At 2 cm
// of noise a bound of 4 noise sigmas let 0.62% of the Leonhardstrasse DSM's
// truly hidden cells be KNOWN, 6 sigmas 15% of the obstacle course's; 3
// sigmas none and one of 4,862: locus_ltm_eval.)
template <typename SampleAt>
CellEvidence FrameView::FitCrossing(double z_top_m, double dz, int crossing, int half_window,
                                    SampleAt&& sample_at, bool across_gap) const {
  constexpr int kMinSamplesAboveGap = 2;
  constexpr double kMaxResidualOverNoise = 3.0;
  const double z_below = z_top_m - crossing * dz;
  // Ground that bends bends g too, more the wider the view angle the
  // window spans (centimetres over +-8 pixels of a 64-pixel, 60 degree
  // image): the window ends where its samples' image lies more than
  // noise_fit_half_window_rad from the crossing's, however long the step.
  const LineSample at_crossing = sample_at(crossing);
  const double max_offset_sq_px = noise_fit_half_window_px_ * noise_fit_half_window_px_;
  double n = 0.0, sum_t = 0.0, sum_g = 0.0, sum_tt = 0.0, sum_tg = 0.0, sum_gg = 0.0;
  // j counts samples upwards from the crossing.
  enum class Take { kTaken, kSkipped, kEnd };
  const auto take = [&](int j) {
    const LineSample& s = sample_at(crossing - j);
    if (s.kind != LineSample::Kind::kValid) {
      return across_gap && s.kind == LineSample::Kind::kInvalid ? Take::kSkipped : Take::kEnd;
    }
    const double d_row = s.row - at_crossing.row, d_col = s.col - at_crossing.col;
    if (d_row * d_row + d_col * d_col > max_offset_sq_px) return Take::kEnd;
    const double g = s.g;
    n += 1.0;
    sum_t += j;
    sum_g += g;
    sum_tt += static_cast<double>(j) * j;
    sum_tg += j * g;
    sum_gg += g * g;
    return Take::kTaken;
  };
  // The lowest and highest samples taken, and how many lie above the crossing.
  int lowest = 0, highest = 0, above = 0;
  for (int j = 0; j > -half_window; --j) {
    const Take taken = take(j);
    if (taken == Take::kEnd) break;
    if (taken == Take::kTaken) lowest = j;
  }
  for (int j = 1; j <= half_window; ++j) {
    const Take taken = take(j);
    if (taken == Take::kEnd) break;
    if (taken == Take::kTaken) highest = j, ++above;
  }
  if (across_gap && above < kMinSamplesAboveGap) return {};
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
  const double residual_ss =
      std::max(0.0, sum_gg - sum_g * sum_g / n - slope_per_step * slope_per_step * s_tt);
  const double residual_sigma = n > 2.0 ? std::sqrt(residual_ss / (n - 2.0)) : 0.0;
  // The range noise in g: measured ranges across the window differ by far
  // less than the noise scales with them.
  const double noise_g = frame_.frame.conversion.EstimateRangeStddevM() / at_crossing.measured_m;
  if (across_gap && residual_sigma > kMaxResidualOverNoise * noise_g) return {};
  const double sigma_g = std::max(noise_g, residual_sigma);
  const double variance =
      sigma_g * sigma_g / (slope * slope) *
      (1.0 / independent + (n / independent) * (zero_t - mean_t) * (zero_t - mean_t) / s_tt);
  return {CellLabel::kKnown, z_below + zero_t * dz, std::sqrt(variance), 0.0,
          CurvatureBiasM(lowest, highest, mean_t, zero_t, slope_per_step, dz, crossing, sample_at,
                         across_gap)};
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
                                 SampleAt&& sample_at, bool across_gap) {
  const auto left_out = [&](int j) {
    return across_gap && sample_at(crossing - j).kind != LineSample::Kind::kValid;
  };
  double n = 0.0, sum_uu = 0.0, sum_uuu = 0.0;
  for (int j = lowest; j <= highest; ++j) {
    if (left_out(j)) continue;
    const double u = j - mean_t;
    n += 1.0;
    sum_uu += u * u;
    sum_uuu += u * u * u;
  }
  const double alpha = sum_uuu / sum_uu, beta = sum_uu / n;
  const auto p2 = [alpha, beta](double u) { return u * u - alpha * u - beta; };
  double sum_pp = 0.0, sum_pg = 0.0;
  for (int j = lowest; j <= highest; ++j) {
    if (left_out(j)) continue;
    const LineSample& s = sample_at(crossing - j);
    const double p = p2(j - mean_t);
    sum_pp += p * p;
    sum_pg += p * s.g;
  }
  if (!(sum_pp > 0.0)) return 0.0;
  return std::abs(sum_pg / sum_pp * p2(zero_t - mean_t) / slope_per_step) * dz;
}

}  // namespace locus::core::solver

#endif  // LOCUS_CORE_LOCUS_SOLVER_CROSSING_FIT_H_
