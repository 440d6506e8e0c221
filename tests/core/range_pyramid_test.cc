// RangePyramid::InterpolableBeyond answers exactly what comparing with
// MinInterpolableRange would, on random images with invalid quads, for
// regions of every size and for thresholds at, above and below the minimum.

#include "core/range_pyramid.h"

#include <limits>
#include <random>
#include <utility>

#include "gtest/gtest.h"

namespace locus::core {
namespace {

TEST(RangePyramid, InterpolableBeyondAgreesWithTheMinimumOverEveryRegion) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> range_m(1.0f, 20.0f);
  constexpr int kSide = 64;
  cv::Mat1f range(kSide, kSide);
  cv::Mat1b quad_ok(kSide - 1, kSide - 1);
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) range(r, c) = range_m(random);
  }
  for (int r = 0; r < kSide - 1; ++r) {
    for (int c = 0; c < kSide - 1; ++c) quad_ok(r, c) = random() % 400 != 0;  // 0.25% invalid
  }
  const RangePyramid pyramid(range, quad_ok);
  std::uniform_int_distribution<int> corner(-3, kSide + 2);
  int agreed = 0, beyond = 0, not_interpolable = 0;
  for (int trial = 0; trial < 20'000; ++trial) {
    int row0 = corner(random), row1 = corner(random), col0 = corner(random), col1 = corner(random);
    if (row0 > row1) std::swap(row0, row1);
    if (col0 > col1) std::swap(col0, col1);
    const float minimum = pyramid.MinInterpolableRange(row0, col0, row1, col1);
    not_interpolable += minimum == -std::numeric_limits<float>::infinity();
    for (const double threshold_m :
         {static_cast<double>(minimum), minimum - 1e-3, minimum + 1e-3, 0.5, 25.0}) {
      const bool expected = threshold_m < minimum;
      beyond += expected;
      ASSERT_EQ(pyramid.InterpolableBeyond(threshold_m, row0, col0, row1, col1), expected)
          << "quads [" << row0 << ", " << row1 << "] x [" << col0 << ", " << col1 << "], threshold "
          << threshold_m << ", minimum " << minimum;
      ++agreed;
    }
  }
  EXPECT_EQ(agreed, 100'000);
  EXPECT_GT(beyond, 5'000);            // both answers are exercised
  EXPECT_GT(not_interpolable, 1'000);  // and regions with an invalid quad
}

TEST(RangePyramid, EmptyPyramidHasNothingInterpolable) {
  const RangePyramid pyramid;
  EXPECT_FALSE(pyramid.InterpolableBeyond(0.0, 0, 0, 3, 3));
}

}  // namespace
}  // namespace locus::core
