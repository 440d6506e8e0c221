#include "core/preprocessing/ambiguity_interval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/preprocessing/pixel_rejection.h"

namespace locus::core {

int RejectBeyondAmbiguity(const AmbiguityIntervalOptions& options, const RangeFrame& frame,
                          cv::Mat1f* range_m, cv::Mat1b* invalid_reason) {
  if (!options.enabled) return 0;
  const cv::Mat1f& range = *range_m;
  const int rows = range.rows, cols = range.cols;
  const double interval = frame.conversion.ambiguity_interval_m;
  const double far = options.far_fraction * interval;
  const double noise_jump = options.noise_sigmas * std::sqrt(2.0) * frame.conversion.range_stddev_m;
  auto tolerance = [&](double unfolded_m) {
    return std::max(
        {options.continuity_min_m, options.continuity_relative * unfolded_m, noise_jump});
  };
  auto may_be_folded = [&](int r, int c) {
    const float measured = range(r, c);
    if (std::isnan(measured)) return false;
    const double x = (measured + interval) / options.reflectance_falloff_range_m;
    const double envelope =
        options.reflectance_floor_counts + options.reflectance_span_counts / (1.0 + x * x);
    return frame.reflectance[static_cast<std::size_t>(r) * cols + c] <=
           options.max_brightness_ratio * envelope;
  };

  // Seeds: a pixel whose 4-neighbour reads far and is continuous with the
  // pixel's unfolded range.
  cv::Mat1b folded = cv::Mat1b::zeros(rows, cols);
  std::vector<cv::Point> stack;
  std::vector<cv::Point> folded_pixels;
  constexpr int kDr[4] = {-1, 1, 0, 0};
  constexpr int kDc[4] = {0, 0, -1, 1};
  // Row pointers, not Mat indexing: this loop visits every pixel. A missing
  // neighbour reads NaN, which never reads far.
  constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  const double near_limit = interval - far;
  for (int r = 0; r < rows; ++r) {
    const float* row = range[r];
    const float* above = r > 0 ? range[r - 1] : nullptr;
    const float* below = r + 1 < rows ? range[r + 1] : nullptr;
    for (int c = 0; c < cols; ++c) {
      const float near = row[c];
      if (std::isnan(near) || near > near_limit) continue;
      // Up, down, left, right, as the growth below visits them.
      const float neighbours[4] = {above != nullptr ? above[c] : kNone,
                                   below != nullptr ? below[c] : kNone, c > 0 ? row[c - 1] : kNone,
                                   c + 1 < cols ? row[c + 1] : kNone};
      bool seed = false;
      for (int k = 0; k < 4 && !seed; ++k) {
        const float neighbour = neighbours[k];
        if (!(neighbour > far)) continue;
        const double unfolded = near + interval;
        seed = std::abs(unfolded - neighbour) <= tolerance(unfolded);
      }
      if (seed && may_be_folded(r, c)) {
        folded(r, c) = 1;
        stack.emplace_back(c, r);
        folded_pixels.emplace_back(c, r);
      }
    }
  }
  // Grow over continuous, dim-enough neighbours.
  while (!stack.empty()) {
    const cv::Point p = stack.back();
    stack.pop_back();
    const float here = range(p.y, p.x);
    const double allowed = tolerance(here + interval);
    for (int k = 0; k < 4; ++k) {
      const int rr = p.y + kDr[k], cc = p.x + kDc[k];
      if (rr < 0 || cc < 0 || rr >= rows || cc >= cols || folded(rr, cc)) continue;
      const float there = range(rr, cc);
      if (std::isnan(there) || std::abs(there - here) > allowed || !may_be_folded(rr, cc)) continue;
      folded(rr, cc) = 1;
      stack.emplace_back(cc, rr);
      folded_pixels.emplace_back(cc, rr);
    }
  }
  // Rejected from the list of folded pixels, not by scanning the image:
  // each is valid until rejected here, so the order does not matter.
  int rejected = 0;
  for (const cv::Point& p : folded_pixels) {
    rejected += preprocessing_internal::Reject(p.y, p.x, PixelRejection::kBeyondAmbiguity, range_m,
                                               invalid_reason);
  }
  return rejected;
}

}  // namespace locus::core
