// The scanner-to-body fit (Umeyama) recovers a known transform from noisy
// pairs and throws out gross detections.

#include "core/calibration_fit.h"

#include <random>
#include <vector>

#include "core/field_error.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;

struct Pairs {
  Pose3 truth;
  std::vector<Eigen::Vector3d> in_sensor, in_body;
};

// 30 feet in a box ahead of and below the body; the sensor sees them with
// `noise_m` per axis.
Pairs MakePairs(double noise_m, uint64_t seed) {
  Pairs pairs;
  pairs.truth = PoseFromTranslationRpy({0.52, -0.03, 1.47}, 0.02, 0.97, -0.01);
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d body(1.3 + 1.2 * u(engine), -0.9 + 1.8 * u(engine),
                               -1.5 + 0.8 * u(engine));
    pairs.in_body.push_back(body);
    pairs.in_sensor.push_back(pairs.truth.inverse() * body +
                              Eigen::Vector3d(noise(engine), noise(engine), noise(engine)));
  }
  return pairs;
}

TEST(CalibrationFit, RecoversTheTransformExactlyWithoutNoise) {
  const Pairs pairs = MakePairs(0.0, 1);
  auto fit = FitSensorInBody(pairs.in_sensor, pairs.in_body);
  ASSERT_THAT(fit, IsOk());
  EXPECT_LT(TranslationDistance(fit->sensor_in_body, pairs.truth), 1e-9);
  EXPECT_LT(RotationAngleBetween(fit->sensor_in_body, pairs.truth), 1e-9);
  EXPECT_EQ(fit->inliers, 30);
  EXPECT_LT(fit->rms_residual_m, 1e-9);
}

TEST(CalibrationFit, RejectsGrossDetectionsAndReportsTheResidual) {
  Pairs pairs = MakePairs(0.01, 2);
  pairs.in_sensor[3] += Eigen::Vector3d(0.5, 0.0, 0.0);  // the leg's shin, not its foot
  pairs.in_sensor[17] += Eigen::Vector3d(0.0, -0.3, 0.2);
  auto fit = FitSensorInBody(pairs.in_sensor, pairs.in_body);
  ASSERT_THAT(fit, IsOk());
  EXPECT_FALSE(fit->inlier[3]);
  EXPECT_FALSE(fit->inlier[17]);
  EXPECT_GE(fit->inliers, 26);
  EXPECT_LT(TranslationDistance(fit->sensor_in_body, pairs.truth), 0.02);
  EXPECT_LT(RotationAngleBetween(fit->sensor_in_body, pairs.truth), 0.5 * M_PI / 180.0);
  EXPECT_NEAR(fit->rms_residual_m, 0.01 * std::sqrt(3.0), 0.01);
}

TEST(CalibrationFit, TooFewOrCollinearFeetAreRefused) {
  const Pairs pairs = MakePairs(0.0, 3);
  const std::vector<Eigen::Vector3d> three(pairs.in_sensor.begin(), pairs.in_sensor.begin() + 3);
  EXPECT_EQ(
      ViolatedField(
          FitSensorInBody(three, {pairs.in_body.begin(), pairs.in_body.begin() + 3}).status()),
      "points");
  std::vector<Eigen::Vector3d> line_sensor, line_body;
  for (int i = 0; i < 6; ++i) {
    line_body.emplace_back(1.5 + 0.1 * i, 0.0, -1.0);
    line_sensor.push_back(pairs.truth.inverse() * line_body.back());
  }
  EXPECT_EQ(ViolatedField(FitSensorInBody(line_sensor, line_body).status()), "points");
}

}  // namespace
}  // namespace locus::core
