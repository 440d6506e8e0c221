#ifndef LOCUS_CORE_PREPROCESSING_RANGE_EDGES_H_
#define LOCUS_CORE_PREPROCESSING_RANGE_EDGES_H_

#include "opencv2/core.hpp"

namespace locus::core {

// Stage 6 (paper section 4.2): range discontinuities by OpenCV's Canny
// operator, for the Local Terrain Mapper (range shadows, occluding edges).
//
// Range noise of 10-15 cm and the steep but smooth range gradients of ground
// seen at grazing incidence both defeat Canny on raw ranges, so the operator
// runs on a normalised gradient:
//  1. the valid ranges are smoothed by a Gaussian of smoothing_sigma_px
//     (normalised convolution: invalid pixels neither count nor leak);
//  2. Sobel gives the gradient g (metres per pixel);
//  3. the smooth trend of |g| (a grey opening of |g| by a square of
//     trend_window_px: a step's gradient is a ridge narrower than the window,
//     a surface's gradient is not) is subtracted, and g is rescaled to that
//     residual magnitude, keeping its direction;
//  4. cv::Canny (L2 norm) on the 16-bit rescaled gradient, with hysteresis
//     thresholds of low/high_threshold_sigmas times the gradient noise that
//     range_stddev_m leaves after the smoothing, but never below the response
//     to a step of min_jump_m;
//  5. an edge pixel stays only where the gradient along its own direction
//     peaks: it exceeds the gradient peak_offset_px either side by Canny's
//     low threshold. A range step is such a peak; a break of slope (a
//     crease, a ridge seen across, a terrace's riser) only changes the
//     gradient from one value to another, so it is no occluding edge
//     (issue 12: the 2-D opening of step 3 let creases through where they
//     bend or cross).
struct RangeEdgeOptions {
  double smoothing_sigma_px = 1.5;
  int trend_window_px = 9;
  double low_threshold_sigmas = 4.0;
  double high_threshold_sigmas = 8.0;
  double min_jump_m = 0.10;
  // About 2.7 smoothing sigmas: the smoothed step's gradient has fallen to
  // 3% of its peak there.
  double peak_offset_px = 4.0;
};

// rows x cols: 255 on range discontinuities, 0 elsewhere (and at invalid
// pixels). `range_m` holds metres, NaN where invalid.
cv::Mat1b DetectRangeEdges(const RangeEdgeOptions& options, const cv::Mat1f& range_m,
                           double range_stddev_m);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_RANGE_EDGES_H_
