#ifndef LOCUS_CORE_PREPROCESSING_LOW_REFLECTANCE_H_
#define LOCUS_CORE_PREPROCESSING_LOW_REFLECTANCE_H_

#include <cstdint>
#include <vector>

#include "opencv2/core.hpp"

namespace locus::core {

// Stage 2 (paper section 4.2): materials that reflect the laser poorly read
// artificially short. A pixel is invalid when its reflectance is below
//   min_reflectance_counts / (1 + (range / falloff_range_m)^2)
// (range the measured one, metres; falloff_range_m <= 0 makes the threshold
// constant). The default threshold sits below the darkest return of a
// natural surface at grazing incidence (the Perceptron's floor is ~200
// counts) and above the dark materials (< ~120 counts).
struct LowReflectanceOptions {
  uint16_t min_reflectance_counts = 150;
  double falloff_range_m = 0.0;
};

// Invalidates the still-valid pixels of `range_m` (rows x cols, metres) whose
// reflectance (row-major, 12-bit counts) is below the threshold; returns how
// many.
int RejectLowReflectance(const LowReflectanceOptions& options,
                         const std::vector<uint16_t>& reflectance, cv::Mat1f* range_m,
                         cv::Mat1b* invalid_reason);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_LOW_REFLECTANCE_H_
