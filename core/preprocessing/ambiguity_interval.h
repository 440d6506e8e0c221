#ifndef LOCUS_CORE_PREPROCESSING_AMBIGUITY_INTERVAL_H_
#define LOCUS_CORE_PREPROCESSING_AMBIGUITY_INTERVAL_H_

#include "core/range_frame.h"
#include "opencv2/core.hpp"

namespace locus::core {

// Stage 4 (paper section 4.2): a phase-measuring scanner folds a surface at
// true range R beyond the ambiguity interval A to R - A. Such a surface is
// found without ground truth from two cues:
//  * geometry: where a continuous surface crosses R = A the measured range
//    drops from about A to about 0 between neighbouring pixels, while the
//    unfolded range (measured + A) stays continuous with the neighbour. Those
//    pixels seed the folded region, which grows over 4-neighbours whose
//    measured ranges stay continuous;
//  * radiometry: a pixel can only be folded when its reflectance is no
//    brighter than a surface at the unfolded range could return:
//      reflectance <= max_brightness_ratio * (floor + span / (1 + ((r + A) / falloff)^2))
//    (the scanner's upper envelope of reflectance against range, at normal
//    incidence). A bright pixel stops the growth, so near ground never joins.
struct AmbiguityIntervalOptions {
  bool enabled = true;
  // The scanner's reflectance envelope (12-bit counts; metres).
  double reflectance_floor_counts = 200.0;
  double reflectance_span_counts = 3800.0;
  double reflectance_falloff_range_m = 20.0;
  double max_brightness_ratio = 1.25;
  // A seed's unfolded neighbour reads beyond this fraction of A.
  double far_fraction = 0.75;
  // Neighbouring ranges are continuous when they differ by at most
  //   max(continuity_min_m, continuity_relative * unfolded range,
  //       noise_sigmas * sqrt(2) * range_stddev_m).
  double continuity_min_m = 0.5;
  double continuity_relative = 0.04;
  double noise_sigmas = 4.0;
};

// Invalidates the folded pixels of `range_m` (metres) of `frame`; returns
// how many.
int RejectBeyondAmbiguity(const AmbiguityIntervalOptions& options, const RangeFrame& frame,
                          cv::Mat1f* range_m, cv::Mat1b* invalid_reason);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_AMBIGUITY_INTERVAL_H_
