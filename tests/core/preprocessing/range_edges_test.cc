#include "core/preprocessing/range_edges.h"

#include <cmath>
#include <cstdio>
#include <random>

#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AnalyticPlane;
using ::locus::testing::IsOk;
using ::locus::testing::RenderPlaneFrame;

// Metres of a plane frame plus Gaussian noise (Box-Muller on mt19937_64, a
// fixed seed); NaN where there is no return.
cv::Mat1f NoisyPlaneRanges(const AnalyticPlane& plane, double sigma_m, uint64_t seed) {
  const RangeFrame frame = RenderPlaneFrame(plane, {0.0, 0.0}, 0.0, 1);
  std::mt19937_64 engine(seed);
  auto uniform = [&] { return (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53; };
  cv::Mat1f range(frame.scanner.rows, frame.scanner.cols);
  for (int r = 0; r < range.rows; ++r) {
    for (int c = 0; c < range.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * range.cols + c;
      const double g = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
      range(r, c) =
          frame.reflectance[i] == 0
              ? NAN
              : static_cast<float>(frame.conversion.MetresFromCounts(frame.range_counts[i]) +
                                   sigma_m * g);
    }
  }
  return range;
}

TEST(RangeEdges, FindsAStepAlongItsWholeLength) {
  // Background at 10 m, a 2 m nearer box in columns [100, 160), rows
  // [80, 180).
  cv::Mat1f range(256, 256, 10.0f);
  range(cv::Rect(100, 80, 60, 100)).setTo(8.0f);
  const cv::Mat1b edges = DetectRangeEdges(RangeEdgeOptions{}, range, 0.003);
  int left = 0, right = 0;
  for (int r = 85; r < 175; ++r) {
    left += edges(r, 99) || edges(r, 100);
    right += edges(r, 159) || edges(r, 160);
  }
  EXPECT_EQ(left, 90);
  EXPECT_EQ(right, 90);
  // Nothing away from the box.
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(0, 0, 90, 256))), 0);
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(110, 90, 40, 80))), 0);
}

// Issue 12: ground whose slope breaks is one surface. Ranges growing
// 2 cm a row above a crease and 15 cm a row below it (a gentle slope
// meeting a grazing one), or a crease folded diagonally across the image,
// give no edge; a 30 cm step on the grazing side still does, whole.
TEST(RangeEdges, BreakOfSlopeIsNoEdgeButAStepOnItIs) {
  constexpr int kBorderPx = 12;
  // The crease along rows, across the image diagonally, and bent into a
  // chevron (where the crease turns, a 2-D opening of the gradient keeps
  // a bump).
  for (const int shape : {0, 1, 2}) {
    cv::Mat1f range(256, 256);
    for (int r = 0; r < 256; ++r) {
      for (int c = 0; c < 256; ++c) {
        const double s = shape == 0 ? r : shape == 1 ? 0.5 * (r + c) : r + 0.7 * std::abs(c - 128);
        range(r, c) =
            static_cast<float>(6.0 + 0.02 * std::min(s, 128.0) + 0.15 * std::max(0.0, s - 128.0));
      }
    }
    // Within the smoothing's reach of the image border the replicated
    // ranges bend the gradient themselves: not judged.
    const cv::Mat1b edges = DetectRangeEdges(RangeEdgeOptions{}, range, 0.003);
    EXPECT_EQ(cv::countNonZero(
                  edges(cv::Rect(kBorderPx, kBorderPx, 256 - 2 * kBorderPx, 256 - 2 * kBorderPx))),
              0)
        << "crease shape " << shape;
  }
  cv::Mat1f range(256, 256);
  for (int r = 0; r < 256; ++r) {
    range.row(r).setTo(6.0 + 0.02 * std::min(r, 128) + 0.15 * std::max(0, r - 128) +
                       (r >= 180 ? 0.3 : 0.0));
  }
  const cv::Mat1b edges = DetectRangeEdges(RangeEdgeOptions{}, range, 0.003);
  int on_step = 0;
  for (int c = 10; c < 246; ++c) on_step += edges(179, c) || edges(180, c);
  EXPECT_EQ(on_step, 236);
  EXPECT_EQ(cv::countNonZero(edges(cv::Rect(0, 100, 256, 60))), 0) << "at the crease";
}

TEST(RangeEdges, NoisyPlanesGiveFewEdges) {
  for (const double sigma : {0.003, 0.10, 0.15}) {
    for (const AnalyticPlane& plane :
         {AnalyticPlane{0.0, 0.0, 0.0}, AnalyticPlane{0.0, 20.0 * M_PI / 180.0, 0.0},
          AnalyticPlane{0.0, 20.0 * M_PI / 180.0, M_PI / 2}}) {
      const cv::Mat1f range = NoisyPlaneRanges(plane, sigma, 42);
      const cv::Mat1b edges = DetectRangeEdges(RangeEdgeOptions{}, range, sigma);
      const double share = cv::countNonZero(edges) / static_cast<double>(range.total());
      std::printf("plane slope %.0f deg, noise %.3f m: %.3f%% edge pixels\n",
                  plane.slope_rad * 180.0 / M_PI, sigma, 100.0 * share);
      EXPECT_LE(share, 0.005) << sigma;
    }
  }
}

TEST(RangeEdges, FindsA50cmStepUnderNoiseOf10cm) {
  cv::Mat1f range = NoisyPlaneRanges(AnalyticPlane{0.0, 0.0, 0.0}, 0.10, 7);
  // An object standing 1 m proud of the ground (ranges 1 m shorter) in the
  // middle of the image.
  const cv::Rect box(96, 96, 64, 64);
  range(box) -= 1.0f;
  const cv::Mat1b edges = DetectRangeEdges(RangeEdgeOptions{}, range, 0.10);
  int found = 0;
  for (int r = box.y + 4; r < box.y + box.height - 4; ++r) {
    bool left = false, right = false;
    for (int d = -2; d <= 1; ++d) {
      left |= edges(r, box.x + d) != 0;
      right |= edges(r, box.x + box.width + d) != 0;
    }
    found += left + right;
  }
  const int expected = 2 * (box.height - 8);
  std::printf("step 1 m under 10 cm noise: %d of %d boundary rows found\n", found, expected);
  EXPECT_GE(found, 0.95 * expected);
}

TEST(PreprocessFrame, QuadsNeverTouchAnEdgePixelAndStatsAddUp) {
  RangeFrame frame = RenderPlaneFrame(AnalyticPlane{0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1);
  // A box nearer by 1 m.
  for (int r = 100; r < 150; ++r)
    for (int c = 100; c < 150; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * frame.scanner.cols + c;
      frame.range_counts[i] = frame.conversion.CountsFromMetres(
          frame.conversion.MetresFromCounts(frame.range_counts[i]) - 1.0);
    }
  // Dark pixels.
  for (int c = 0; c < 10; ++c) frame.reflectance[50 * frame.scanner.cols + c] = 20;
  auto pre = PreprocessFrame(frame);
  ASSERT_THAT(pre, IsOk());
  EXPECT_EQ(pre->stats.low_reflectance, 10);
  EXPECT_GT(pre->stats.known_region_defects, 0);
  EXPECT_GT(pre->stats.edge_pixels, 150);
  int invalid = 0;
  for (int r = 0; r < pre->range_m.rows; ++r)
    for (int c = 0; c < pre->range_m.cols; ++c) {
      const bool nan = std::isnan(pre->range_m(r, c));
      invalid += nan;
      EXPECT_EQ(nan, pre->invalid_reason(r, c) != 0);
    }
  EXPECT_EQ(invalid, pre->stats.rejected_total());
  EXPECT_EQ(pre->valid_pixels, static_cast<int>(pre->range_m.total()) - invalid);
  // The stored edges are the Canny edges plus the pixels of quads the
  // spread test refused; no interpolable quad touches a Canny edge.
  const cv::Mat1b canny =
      DetectRangeEdges(RangeEdgeOptions{}, pre->range_m, pre->frame.conversion.range_stddev_m);
  EXPECT_EQ(cv::countNonZero(canny & ~pre->edges), 0);
  for (int r = 0; r < pre->quad_ok.rows; ++r)
    for (int c = 0; c < pre->quad_ok.cols; ++c) {
      if (!pre->quad_ok(r, c)) continue;
      ASSERT_FALSE(canny(r, c) || canny(r, c + 1) || canny(r + 1, c) || canny(r + 1, c + 1));
    }
  // The box's outline is not interpolable.
  EXPECT_EQ(pre->quad_ok(120, 99), 0);
  EXPECT_EQ(pre->quad_ok(120, 149), 0);
  EXPECT_EQ(pre->quad_ok(120, 120), 1);
}

TEST(PreprocessFrame, MisfitCoatingTableIsAFailedPrecondition) {
  PreprocessOptions options;
  options.known_region_defects.coating_correction.offset_m = cv::Mat1f(10, 10, 0.0f);
  EXPECT_EQ(PreprocessFrame(RenderPlaneFrame(AnalyticPlane{}, {0.0, 0.0}, 0.0, 1), options)
                .status()
                .code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace locus::core
