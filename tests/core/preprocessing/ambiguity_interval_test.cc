#include "core/preprocessing/ambiguity_interval.h"

#include <cmath>

#include "core/preprocessing/pixel_rejection.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

// Rows 0-9: a far surface (true 41-45 m) folded to 1-5 m and dim; rows
// 10-19: the same surface below 40 m; rows 20-29: bright near ground.
RangeFrame FoldedFrame(cv::Mat1f* range) {
  RangeFrame frame;
  frame.scanner.rows = 30;
  frame.scanner.cols = 8;
  frame.reflectance.assign(30 * 8, 0);
  *range = cv::Mat1f(30, 8);
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 8; ++c) {
      const double true_range = r < 20 ? 45.0 - 0.4 * r : 10.0 - 0.1 * (r - 20);
      (*range)(r, c) = static_cast<float>(true_range >= 40.0 ? true_range - 40.0 : true_range);
      frame.reflectance[r * 8 + c] = r < 20 ? 500 : 3000;
    }
  }
  return frame;
}

TEST(AmbiguityInterval, RejectsTheFoldedRegionOnly) {
  cv::Mat1f range;
  const RangeFrame frame = FoldedFrame(&range);
  cv::Mat1b reason = cv::Mat1b::zeros(30, 8);
  // True ranges 45 - 0.4 r >= 40 for r <= 12.
  EXPECT_EQ(RejectBeyondAmbiguity(AmbiguityIntervalOptions{}, frame, &range, &reason), 13 * 8);
  for (int c = 0; c < 8; ++c) {
    for (int r = 0; r < 30; ++r) {
      EXPECT_EQ(std::isnan(range(r, c)), r <= 12) << r << "," << c;
    }
  }
  EXPECT_EQ(reason(0, 0), static_cast<uint8_t>(PixelRejection::kBeyondAmbiguity));
}

TEST(AmbiguityInterval, ABrightPixelCannotBeFolded) {
  cv::Mat1f range;
  RangeFrame frame = FoldedFrame(&range);
  // Brighter than any surface at 41+ m could return.
  for (int c = 0; c < 8; ++c) frame.reflectance[12 * 8 + c] = 3000;
  EXPECT_EQ(RejectBeyondAmbiguity(AmbiguityIntervalOptions{}, frame, &range, nullptr), 0);
}

TEST(AmbiguityInterval, NoFarPixelsNoRejection) {
  RangeFrame frame;
  frame.scanner.rows = 4;
  frame.scanner.cols = 4;
  frame.reflectance.assign(16, 300);
  cv::Mat1f range(4, 4, 3.0f);
  EXPECT_EQ(RejectBeyondAmbiguity(AmbiguityIntervalOptions{}, frame, &range, nullptr), 0);
}

}  // namespace
}  // namespace locus::core
