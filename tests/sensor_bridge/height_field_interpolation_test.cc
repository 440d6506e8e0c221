// The true surface is the bilinear interpolant of the samples: exact on
// bilinear functions, clamped outside the grid, validated on construction.

#include <cmath>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "tests/support/status_matchers.h"

namespace locus::sim {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// z = 0.3 + 0.2 x - 0.1 y + 0.05 x y: bilinear, so interpolation is exact.
double Bilinear(double x, double y) { return 0.3 + 0.2 * x - 0.1 * y + 0.05 * x * y; }

HeightField BilinearField() {
  return HeightField::FromFunction(Eigen::Vector2d(-1.0, 2.0), 0.25, 9, 13, Bilinear);
}

TEST(HeightFieldInterpolationTest, SamplesSitAtOriginPlusColAlongXRowAlongY) {
  const HeightField field = BilinearField();
  EXPECT_EQ(field.rows(), 9);
  EXPECT_EQ(field.cols(), 13);
  EXPECT_DOUBLE_EQ(field.resolution_m(), 0.25);
  EXPECT_DOUBLE_EQ(field.max_x_m(), -1.0 + 12 * 0.25);
  EXPECT_DOUBLE_EQ(field.max_y_m(), 2.0 + 8 * 0.25);
  EXPECT_FLOAT_EQ(field.sample(3, 5),
                  static_cast<float>(Bilinear(-1.0 + 5 * 0.25, 2.0 + 3 * 0.25)));
  EXPECT_FLOAT_EQ(field.samples()[3 * 13 + 5], field.sample(3, 5));
}

TEST(HeightFieldInterpolationTest, InterpolatesBilinearFunctionsExactly) {
  const HeightField field = BilinearField();
  for (double y = 2.0; y <= 4.0; y += 0.0731) {
    for (double x = -1.0; x <= 2.0; x += 0.0917) {
      EXPECT_NEAR(field.HeightAt(x, y), Bilinear(x, y), 1e-6) << x << ", " << y;
    }
  }
}

TEST(HeightFieldInterpolationTest, GradientAndNormalMatchTheSurface) {
  const HeightField field = BilinearField();
  const double x = 0.37, y = 3.11;
  const Eigen::Vector2d g = field.GradientAt(x, y);
  EXPECT_NEAR(g.x(), 0.2 + 0.05 * y, 1e-5);
  EXPECT_NEAR(g.y(), -0.1 + 0.05 * x, 1e-5);
  const Eigen::Vector3d n = field.NormalAt(x, y);
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_GT(n.z(), 0.0);
  EXPECT_NEAR(n.dot(Eigen::Vector3d(1.0, 0.0, g.x())), 0.0, 1e-9);
}

TEST(HeightFieldInterpolationTest, ClampsToTheBorderOutsideTheGrid) {
  const HeightField field = BilinearField();
  EXPECT_NEAR(field.HeightAt(-5.0, 3.0), field.HeightAt(-1.0, 3.0), 1e-9);
  EXPECT_NEAR(field.HeightAt(10.0, 30.0), field.HeightAt(2.0, 4.0), 1e-9);
  EXPECT_NEAR(field.HeightAt(0.5, -7.0), field.HeightAt(0.5, 2.0), 1e-9);
  EXPECT_TRUE(field.Contains(-1.0, 2.0));
  EXPECT_TRUE(field.Contains(2.0, 4.0));
  EXPECT_FALSE(field.Contains(2.001, 3.0));
  EXPECT_FALSE(field.Contains(0.0, 1.999));
}

TEST(HeightFieldInterpolationTest, ReportsTheHeightRangeOfItsSamples) {
  const HeightField field = BilinearField();
  float lo = field.samples().front(), hi = lo;
  for (float h : field.samples()) {
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_DOUBLE_EQ(field.min_height_m(), lo);
  EXPECT_DOUBLE_EQ(field.max_height_m(), hi);
}

TEST(HeightFieldInterpolationTest, CreateRejectsInvalidGridsNamingTheArgument) {
  const Eigen::Vector2d origin(0.0, 0.0);
  EXPECT_THAT(HeightField::Create(origin, 0.1, 2, 2, std::vector<float>(4, 0.0f)), IsOk());
  EXPECT_THAT(HeightField::Create(origin, 0.0, 2, 2, std::vector<float>(4, 0.0f)),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("resolution_m")));
  EXPECT_THAT(HeightField::Create(origin, 0.1, 1, 2, std::vector<float>(2, 0.0f)),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("rows")));
  EXPECT_THAT(HeightField::Create(origin, 0.1, 2, 2, std::vector<float>(3, 0.0f)),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("heights_m")));
  EXPECT_THAT(HeightField::Create(origin, 0.1, 2, 2, {0.0f, NAN, 0.0f, 0.0f}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("heights_m")));
  EXPECT_THAT(HeightField::Create(Eigen::Vector2d(NAN, 0.0), 0.1, 2, 2, std::vector<float>(4)),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("origin_m")));
}

TEST(HeightFieldInterpolationDeathTest, ConstructorAbortsOnAnInvalidGrid) {
  EXPECT_DEATH(HeightField(Eigen::Vector2d::Zero(), 0.1, 2, 2, std::vector<float>(3)),
               "HeightField");
}

}  // namespace
}  // namespace locus::sim
