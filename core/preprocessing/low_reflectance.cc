#include "core/preprocessing/low_reflectance.h"

#include <cmath>

#include "core/preprocessing/pixel_rejection.h"

namespace locus::core {

int RejectLowReflectance(const LowReflectanceOptions& options,
                         const std::vector<uint16_t>& reflectance, cv::Mat1f* range_m,
                         cv::Mat1b* invalid_reason) {
  int rejected = 0;
  const double base = options.min_reflectance_counts;
  if (base <= 0.0) return 0;
  const bool constant = !(options.falloff_range_m > 0.0);
  const double inv_falloff = constant ? 0.0 : 1.0 / options.falloff_range_m;
  for (int r = 0; r < range_m->rows; ++r) {
    const float* row = (*range_m)[r];
    const uint16_t* refl = reflectance.data() + static_cast<std::size_t>(r) * range_m->cols;
    for (int c = 0; c < range_m->cols; ++c) {
      if (std::isnan(row[c])) continue;
      double threshold = base;
      if (!constant) {
        const double x = row[c] * inv_falloff;
        threshold = base / (1.0 + x * x);
      }
      if (refl[c] < threshold) {
        rejected += preprocessing_internal::Reject(r, c, PixelRejection::kLowReflectance, range_m,
                                                   invalid_reason);
      }
    }
  }
  return rejected;
}

}  // namespace locus::core
