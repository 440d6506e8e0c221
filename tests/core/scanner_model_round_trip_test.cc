// Pixel -> ray -> point -> pixel is the identity, and counts <-> metres is
// exact to the quantisation step.

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/scanner_model.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

TEST(ScannerModelRoundTrip, EveryPixelCentreProjectsBackWithin1e6Pixel) {
  const ScannerModel scanner;
  double worst = 0.0;
  for (int r = 0; r < scanner.rows; ++r) {
    for (int c = 0; c < scanner.cols; ++c) {
      for (double range_m : {0.5, 4.0, 39.0}) {
        const Eigen::Vector3d ray = scanner.RayForPixel(r, c);
        ASSERT_NEAR(ray.norm(), 1.0, 1e-12);
        const auto pixel = scanner.Project(ray * range_m);
        ASSERT_TRUE(pixel.has_value());
        worst = std::max({worst, std::abs(pixel->row - r), std::abs(pixel->col - c)});
        ASSERT_NEAR(pixel->range_m, range_m, 1e-9);
      }
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(ScannerModelRoundTrip, SubpixelCoordinatesRoundTrip) {
  const ScannerModel scanner{
      .rows = 200, .cols = 300, .azimuth_fov_rad = 0.9, .elevation_fov_rad = 0.7};
  for (double row = -0.4; row < scanner.rows; row += 7.3) {
    for (double col = -0.4; col < scanner.cols; col += 11.1) {
      const auto pixel = scanner.Project(scanner.RayThrough(row, col) * 3.0);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_NEAR(pixel->row, row, 1e-6);
      EXPECT_NEAR(pixel->col, col, 1e-6);
    }
  }
}

TEST(ScannerModelConventions, BoresightAzimuthAndElevationSigns) {
  const ScannerModel scanner;
  // The image centre looks along +x.
  const Eigen::Vector3d centre = scanner.RayThrough(127.5, 127.5);
  EXPECT_NEAR(centre.x(), 1.0, 1e-12);
  // Column 0 looks left (+y), row 0 looks up (+z).
  EXPECT_GT(scanner.RayForPixel(128, 0).y(), 0.0);
  EXPECT_GT(scanner.RayForPixel(0, 128).z(), 0.0);
  // Corner rays sit half a pixel inside the 60 degree field of view.
  const double half_fov = 0.5 * scanner.azimuth_fov_rad;
  const double half_pixel = 0.5 * scanner.azimuth_fov_rad / scanner.cols;
  const Eigen::Vector3d left = scanner.RayForPixel(128, 0);
  EXPECT_NEAR(std::atan2(left.y(), left.x()), half_fov - half_pixel, 1e-12);
}

TEST(AtanOfRatio, MatchesStdAtan2Within1e10RadForPositiveX) {
  double worst = 0.0;
  for (double angle = -1.5707; angle <= 1.5707; angle += 1.3e-4) {
    for (double r : {1e-3, 1.0, 37.0}) {
      const double x = r * std::cos(angle), y = r * std::sin(angle);
      worst = std::max(worst, std::abs(AtanOfRatio(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_EQ(AtanOfRatio(0.0, 2.0), 0.0);
  EXPECT_NEAR(AtanOfRatio(1e6, 1e-6), std::atan2(1e6, 1e-6), 1e-15);
  EXPECT_NEAR(AtanOfRatio(-3.0, 1.0), std::atan2(-3.0, 1.0), 1e-12);
}

TEST(AtanOfRatioFloat, WithinAFewFloatUlpsOfTheAngle) {
  // Relative error: what bounds the float projection's pixel error at any
  // field of view (an angle's error over the pixel's angle).
  double worst_abs = 0.0, worst_rel = 0.0;
  for (double angle = -1.5707; angle <= 1.5707; angle += 1.1e-5) {
    for (double r : {1e-3, 1.0, 37.0}) {
      const float x = static_cast<float>(r * std::cos(angle));
      const float y = static_cast<float>(r * std::sin(angle));
      const double truth = std::atan2(static_cast<double>(y), static_cast<double>(x));
      const double error = std::abs(AtanOfRatioFloat(y, x) - truth);
      worst_abs = std::max(worst_abs, error);
      if (truth != 0.0) worst_rel = std::max(worst_rel, error / std::abs(truth));
    }
  }
  std::printf("AtanOfRatioFloat: worst %.3g rad, %.3g of the angle\n", worst_abs, worst_rel);
  EXPECT_LT(worst_abs, 4e-7);
  EXPECT_LT(worst_rel, 4e-7);
  EXPECT_EQ(AtanOfRatioFloat(0.0f, 2.0f), 0.0f);
}

// ProjectFour against Project (double) on the same double points, rounded
// to float as the solver rounds them: the whole float path's error.
TEST(ScannerModelProjection, ProjectFourWithinAThousandthOfAPixelOfProject) {
  const ScannerModel scanners[] = {
      ScannerModel{},
      ScannerModel{.rows = 4096, .cols = 4096, .azimuth_fov_rad = 3.1, .elevation_fov_rad = 3.1},
      ScannerModel{.rows = 4096, .cols = 4096, .azimuth_fov_rad = 1e-3, .elevation_fov_rad = 1e-3},
      ScannerModel{.rows = 64, .cols = 1024, .azimuth_fov_rad = 2.0, .elevation_fov_rad = 0.5}};
  for (const ScannerModel& scanner : scanners) {
    const PixelScales scales = scanner.Scales();
    double worst_px = 0.0, worst_range = 0.0;
    const double row_step = scanner.rows / 97.0, col_step = scanner.cols / 89.0;
    for (double row = -2.0; row < scanner.rows + 2.0; row += row_step) {
      for (double col = -2.0; col < scanner.cols + 2.0; col += col_step) {
        PixelScales::Four four;
        std::array<Eigen::Vector3d, PixelScales::kLanes> points;
        const double ranges[PixelScales::kLanes] = {0.04, 3.0, 39.0, 4000.0};
        for (int l = 0; l < PixelScales::kLanes; ++l) {
          points[l] = scanner.RayThrough(row, col) * ranges[l];
          four.x[l] = static_cast<float>(points[l].x());
          four.y[l] = static_cast<float>(points[l].y());
          four.z[l] = static_cast<float>(points[l].z());
        }
        scales.ProjectFour(&four);
        for (int l = 0; l < PixelScales::kLanes; ++l) {
          const std::optional<PixelProjection> pixel = scales.Project(points[l]);
          ASSERT_TRUE(pixel.has_value());
          worst_px = std::max(
              {worst_px, std::abs(four.row[l] - pixel->row), std::abs(four.col[l] - pixel->col)});
          worst_range =
              std::max(worst_range, std::abs(four.range_m[l] - pixel->range_m) / pixel->range_m);
        }
      }
    }
    std::printf("%dx%d, %.3g x %.3g rad: worst %.3g px, range %.3g of itself\n", scanner.rows,
                scanner.cols, scanner.elevation_fov_rad, scanner.azimuth_fov_rad, worst_px,
                worst_range);
    EXPECT_LT(worst_px, 1e-3);
    EXPECT_LT(worst_range, 3e-7);
  }
}

TEST(ScannerModelProjection, PointsBehindTheSensorDoNotProject) {
  const ScannerModel scanner;
  EXPECT_FALSE(scanner.Project(Eigen::Vector3d(-1.0, 0.0, 0.0)).has_value());
  EXPECT_FALSE(scanner.Project(Eigen::Vector3d::Zero()).has_value());
  const auto outside = scanner.Project(Eigen::Vector3d(1.0, 5.0, 0.0));
  ASSERT_TRUE(outside.has_value());
  EXPECT_FALSE(scanner.Contains(outside->row, outside->col));
}

TEST(RangeConversion, CountsToMetresIsExactAndMetresToCountsWithinHalfAStep) {
  const RangeConversion conversion{.offset_m = 0.25, .scale_m_per_count = 40.0 / 4096.0};
  for (int counts = 0; counts <= kMaxCounts12Bit; ++counts) {
    const double metres = conversion.MetresFromCounts(static_cast<uint16_t>(counts));
    ASSERT_DOUBLE_EQ(metres, 0.25 + counts * 40.0 / 4096.0);
    ASSERT_EQ(conversion.CountsFromMetres(metres), counts);
  }
  for (double range_m = 0.25; range_m < 40.2; range_m += 0.0037) {
    const uint16_t counts = conversion.CountsFromMetres(range_m);
    ASSERT_LE(std::abs(conversion.MetresFromCounts(counts) - range_m),
              0.5 * conversion.scale_m_per_count + 1e-12);
  }
}

TEST(RangeConversion, OutOfRangeMetresClampTo12Bits) {
  const RangeConversion conversion;
  EXPECT_EQ(conversion.CountsFromMetres(-3.0), 0);
  EXPECT_EQ(conversion.CountsFromMetres(1000.0), kMaxCounts12Bit);
}

TEST(RangeConversion, ValidationNamesTheField) {
  RangeConversion conversion;
  conversion.scale_m_per_count = 0.0;
  EXPECT_NE(conversion.Validate().message().find("scale_m_per_count"), std::string::npos);
  conversion = RangeConversion{};
  conversion.ambiguity_interval_m = std::nan("");
  EXPECT_NE(conversion.Validate().message().find("ambiguity_interval_m"), std::string::npos);
  EXPECT_TRUE(RangeConversion{}.Validate().ok());
}

}  // namespace
}  // namespace locus::core
