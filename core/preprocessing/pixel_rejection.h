#ifndef LOCUS_CORE_PREPROCESSING_PIXEL_REJECTION_H_
#define LOCUS_CORE_PREPROCESSING_PIXEL_REJECTION_H_

#include <cmath>
#include <cstdint>
#include <limits>

#include "opencv2/core.hpp"

namespace locus::core {

// Why preprocessing invalidated a pixel (PreprocessedFrame::invalid_reason).
// The first stage to reject a pixel owns it.
enum class PixelRejection : uint8_t {
  kValid = 0,
  kNoReturn = 1,           // reflectance 0: the scanner saw nothing
  kKnownRegionDefect = 2,  // bottom-corner exit-aperture mask
  kLowReflectance = 3,     // too dark for a trustworthy range
  kBeyondAmbiguity = 4,    // range folded modulo the ambiguity interval
  kRobotLeg = 5,           // the robot's own leg in view
  kMixedPixel = 6,         // blend of foreground and background at an edge
};

namespace preprocessing_internal {

inline constexpr float kInvalidRange = std::numeric_limits<float>::quiet_NaN();

// Invalidates a still-valid pixel for `reason`; returns 1 if it was valid.
inline int Reject(int row, int col, PixelRejection reason, cv::Mat1f* range_m,
                  cv::Mat1b* invalid_reason) {
  float& range = (*range_m)(row, col);
  if (std::isnan(range)) return 0;
  range = kInvalidRange;
  if (invalid_reason != nullptr && !invalid_reason->empty()) {
    (*invalid_reason)(row, col) = static_cast<uint8_t>(reason);
  }
  return 1;
}

}  // namespace preprocessing_internal
}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_PIXEL_REJECTION_H_
