#include "core/preprocessing/mixed_pixels.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/preprocessing/pixel_rejection.h"

namespace locus::core {

int RejectMixedPixels(const MixedPixelOptions& options, double range_stddev_m, cv::Mat1f* range_m,
                      cv::Mat1b* invalid_reason) {
  if (!options.enabled) return 0;
  const int cols = range_m->cols;
  const int lookahead = std::max(1, options.lookahead_px);
  const double noise_jump = options.noise_sigmas * std::sqrt(2.0) * range_stddev_m;
  const double jump_floor = std::max(options.min_jump_m, noise_jump);
  std::vector<int> marked;
  int rejected = 0;
  for (int r = 0; r < range_m->rows; ++r) {
    const float* row = (*range_m)[r];
    marked.clear();
    for (int c = 1; c + 1 < cols; ++c) {
      if (std::isnan(row[c])) continue;
      const float left = row[c - 1];
      if (std::isnan(left)) continue;
      const double jump = std::max(options.relative_jump * left, jump_floor);
      for (int k = 1; k <= lookahead && c + k < cols; ++k) {
        const float right = row[c + k];
        if (std::isnan(right)) continue;
        if (right - left > jump) marked.push_back(c);
        break;
      }
    }
    // Decide on the row as read, then reject.
    for (int c : marked) {
      rejected += preprocessing_internal::Reject(r, c, PixelRejection::kMixedPixel, range_m,
                                                 invalid_reason);
    }
  }
  return rejected;
}

}  // namespace locus::core
