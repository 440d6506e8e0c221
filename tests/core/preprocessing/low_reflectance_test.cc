#include "core/preprocessing/low_reflectance.h"

#include <cmath>
#include <vector>

#include "core/preprocessing/pixel_rejection.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

TEST(LowReflectance, RejectsPixelsBelowTheThreshold) {
  cv::Mat1f range(1, 4, 5.0f);
  const std::vector<uint16_t> reflectance = {100, 149, 150, 3000};
  LowReflectanceOptions options;  // 150 counts, constant
  cv::Mat1b reason = cv::Mat1b::zeros(1, 4);
  EXPECT_EQ(RejectLowReflectance(options, reflectance, &range, &reason), 2);
  EXPECT_TRUE(std::isnan(range(0, 0)));
  EXPECT_TRUE(std::isnan(range(0, 1)));
  EXPECT_FALSE(std::isnan(range(0, 2)));
  EXPECT_EQ(reason(0, 1), static_cast<uint8_t>(PixelRejection::kLowReflectance));
}

TEST(LowReflectance, RangeDependentThresholdFallsWithRange) {
  cv::Mat1f range(1, 2);
  range(0, 0) = 1.0f;
  range(0, 1) = 20.0f;
  const std::vector<uint16_t> reflectance = {120, 120};
  LowReflectanceOptions options;
  options.min_reflectance_counts = 200;
  options.falloff_range_m = 20.0;  // 200 at 0 m, 100 at 20 m
  EXPECT_EQ(RejectLowReflectance(options, reflectance, &range, nullptr), 1);
  EXPECT_TRUE(std::isnan(range(0, 0)));
  EXPECT_FALSE(std::isnan(range(0, 1)));
}

}  // namespace
}  // namespace locus::core
