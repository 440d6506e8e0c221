// RangePyramid::InterpolableBeyond answers exactly what comparing with
// MinInterpolableRange would, on random images with invalid quads, for
// regions of every size and for thresholds at, above and below the minimum.

#include "core/range_pyramid.h"

#include <algorithm>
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

// The minimum over quads [row0, row1] x [col0, col1] of their four
// corners, -infinity when one may not be interpolated.
float BruteMinimum(const cv::Mat1f& range, const cv::Mat1b& quad_ok, int row0, int col0, int row1,
                   int col1) {
  float m = std::numeric_limits<float>::infinity();
  for (int r = row0; r <= row1; ++r) {
    for (int c = col0; c <= col1; ++c) {
      m = std::min(m, quad_ok(r, c) ? std::min({range(r, c), range(r, c + 1), range(r + 1, c),
                                                range(r + 1, c + 1)})
                                    : -std::numeric_limits<float>::infinity());
    }
  }
  return m;
}

// Over a region of 2^k x 2^k quads aligned on 2^k, the pyramid reads a
// level whose blocks tile it exactly: its answer is the region's minimum
// (BruteMinimum). Odd sizes put partial blocks at the right and bottom
// edges of the coarser levels; a range falling towards the bottom-right
// corner puts every region's minimum there, in them.
TEST(RangePyramid, AlignedRegionsGiveTheirExactMinimum) {
  std::mt19937 random(11);
  std::uniform_real_distribution<float> range_m(1.0f, 20.0f);
  constexpr int kRows = 61, kCols = 47;
  for (const bool ramp : {false, true}) {
    SCOPED_TRACE(ramp ? "falling to the bottom-right corner" : "random");
    cv::Mat1f range(kRows, kCols);
    cv::Mat1b quad_ok(kRows - 1, kCols - 1);
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c) range(r, c) = ramp ? 200.0f - r - c : range_m(random);
    }
    for (int r = 0; r < kRows - 1; ++r) {
      for (int c = 0; c < kCols - 1; ++c) quad_ok(r, c) = ramp || random() % 300 != 0;
    }
    const RangePyramid pyramid(range, quad_ok);
    int regions = 0, not_interpolable = 0;
    for (int side = 1; side <= 64; side *= 2) {
      for (int row0 = 0; row0 < quad_ok.rows; row0 += side) {
        for (int col0 = 0; col0 < quad_ok.cols; col0 += side) {
          const float expected =
              BruteMinimum(range, quad_ok, row0, col0, std::min(row0 + side, quad_ok.rows) - 1,
                           std::min(col0 + side, quad_ok.cols) - 1);
          ASSERT_EQ(pyramid.MinInterpolableRange(row0, col0, row0 + side - 1, col0 + side - 1),
                    expected)
              << side << " quads at " << row0 << ", " << col0;
          not_interpolable += expected == -std::numeric_limits<float>::infinity();
          ++regions;
        }
      }
    }
    EXPECT_GT(regions, 1'000);
    if (!ramp) EXPECT_GT(not_interpolable, 10);
  }
}

TEST(RangePyramid, EmptyPyramidHasNothingInterpolable) {
  const RangePyramid pyramid;
  EXPECT_FALSE(pyramid.InterpolableBeyond(0.0, 0, 0, 3, 3));
}

}  // namespace
}  // namespace locus::core
