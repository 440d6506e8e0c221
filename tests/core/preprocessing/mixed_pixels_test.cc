#include "core/preprocessing/mixed_pixels.h"

#include <cmath>

#include "core/preprocessing/pixel_rejection.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

cv::Mat1f Row(std::initializer_list<float> values) {
  cv::Mat1f row(1, static_cast<int>(values.size()));
  int c = 0;
  for (float v : values) row(0, c++) = v;
  return row;
}

TEST(MixedPixels, RejectsThePixelBetweenANearLeftAndAFarRight) {
  // An object at 5 m on the left, background at 10 m; column 3 mixes both.
  cv::Mat1f range = Row({5.0f, 5.0f, 5.0f, 7.5f, 10.0f, 10.0f, 10.0f});
  cv::Mat1b reason = cv::Mat1b::zeros(1, 7);
  EXPECT_GE(RejectMixedPixels(MixedPixelOptions{}, 0.1, &range, &reason), 1);
  EXPECT_TRUE(std::isnan(range(0, 3)));
  EXPECT_EQ(reason(0, 3), static_cast<uint8_t>(PixelRejection::kMixedPixel));
  EXPECT_FALSE(std::isnan(range(0, 1)));
  EXPECT_FALSE(std::isnan(range(0, 5)));
}

TEST(MixedPixels, LeavesTheLeftSideOfObjectsAndSmoothRampsAlone) {
  // Far on the left, near on the right: the object's left-hand side.
  cv::Mat1f left_side = Row({10.0f, 10.0f, 7.5f, 5.0f, 5.0f});
  EXPECT_EQ(RejectMixedPixels(MixedPixelOptions{}, 0.1, &left_side, nullptr), 0);
  // A ramp rising 10 cm a pixel.
  cv::Mat1f ramp = Row({5.0f, 5.1f, 5.2f, 5.3f, 5.4f, 5.5f});
  EXPECT_EQ(RejectMixedPixels(MixedPixelOptions{}, 0.1, &ramp, nullptr), 0);
}

TEST(MixedPixels, DisabledRejectsNothing) {
  cv::Mat1f range = Row({5.0f, 7.5f, 10.0f});
  MixedPixelOptions options;
  options.enabled = false;
  EXPECT_EQ(RejectMixedPixels(options, 0.1, &range, nullptr), 0);
}

}  // namespace
}  // namespace locus::core
