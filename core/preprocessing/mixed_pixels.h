#ifndef LOCUS_CORE_PREPROCESSING_MIXED_PIXELS_H_
#define LOCUS_CORE_PREPROCESSING_MIXED_PIXELS_H_

#include "opencv2/core.hpp"

namespace locus::core {

// Stage 3 (paper section 4.2): at a depth discontinuity on the right-hand
// side of an object (from the sensor's view: a near object at smaller
// columns, the far background at larger ones), the beam straddles both and
// the scanner reports a blend of the two ranges. Pixel (r, c) is invalid
// when, along its row, the valid range `lookahead_px` pixels to its right
// exceeds the valid range just left of it by more than
//   max(min_jump_m, relative_jump * left range, noise_sigmas * sqrt(2) * range_stddev_m):
// the pixel lies across a near-to-far step and cannot be trusted whatever
// it reads. (Invalid neighbours are skipped up to `lookahead_px` pixels.)
struct MixedPixelOptions {
  bool enabled = true;
  double min_jump_m = 0.5;
  double relative_jump = 0.05;
  double noise_sigmas = 3.5;
  int lookahead_px = 2;
};

// Invalidates the mixed pixels of `range_m` (metres); returns how many.
int RejectMixedPixels(const MixedPixelOptions& options, double range_stddev_m, cv::Mat1f* range_m,
                      cv::Mat1b* invalid_reason);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_MIXED_PIXELS_H_
