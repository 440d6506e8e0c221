// The acceptance of scanner-to-body calibration (issue 11): with the
// simulator's range noise at the paper's level (10 cm) and a mount
// perturbed from nominal (up to 5 cm and 2 degrees per axis), the recovered
// sensor_in_body is within 3 cm and 0.5 degree of the truth, over 20 seeds.

#include "client/calibrate/leg_calibration.h"

#include <iostream>
#include <numbers>

#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/calibration_rig.h"
#include "tests/support/status_matchers.h"

namespace locus::calibrate {
namespace {

using ::locus::testing::IsOk;

constexpr double kDegree = std::numbers::pi / 180.0;

// One case per seed (each a few seconds), 20 in all.
class LegCalibrationSeeds : public ::testing::TestWithParam<uint64_t> {};

TEST_P(LegCalibrationSeeds, RecoversAPerturbedMountWithin3cmAndHalfADegree) {
  const uint64_t seed = GetParam();
  sim::CalibrationRigOptions rig_options;
  rig_options.true_sensor_in_body =
      PerturbedMount(sim::DefaultSensorInBody(), 0.05, 2.0 * kDegree, seed);
  rig_options.range_noise_sigma_m = 0.10;
  rig_options.seed = seed;
  const sim::CalibrationRig rig(rig_options);
  CalibrationOptions options;
  options.seed = seed;
  absl::StatusOr<CalibrationRun> run = CalibrateWithLeg(
      [&rig](const Eigen::Vector3d& foot, uint64_t id) { return rig.FrameWithFootAt(foot, id); },
      options);
  ASSERT_THAT(run, IsOk());
  const double off_m =
      core::TranslationDistance(run->fit.sensor_in_body, rig_options.true_sensor_in_body);
  const double off_rad =
      core::RotationAngleBetween(run->fit.sensor_in_body, rig_options.true_sensor_in_body);
  EXPECT_LE(off_m, 0.03);
  EXPECT_LE(off_rad, 0.5 * kDegree);
  EXPECT_GE(run->detected, 54);
  std::cout << absl::StrFormat(
      "seed %d: translation error %.4f m, rotation error %.3f deg, RMS residual %.4f m, %d of %d "
      "feet found, %d kept\n",
      seed, off_m, off_rad / kDegree, run->fit.rms_residual_m, run->detected, run->commanded,
      run->fit.inliers);
}

INSTANTIATE_TEST_SUITE_P(TwentySeeds, LegCalibrationSeeds, ::testing::Range<uint64_t>(1, 21));

TEST(LegCalibration, APerturbedMountIsNotTheNominalOne) {
  const core::Pose3 mount = PerturbedMount(sim::DefaultSensorInBody(), 0.05, 2.0 * kDegree, 3);
  EXPECT_GT(core::TranslationDistance(mount, sim::DefaultSensorInBody()), 0.01);
  EXPECT_GT(core::RotationAngleBetween(mount, sim::DefaultSensorInBody()), 0.5 * kDegree);
}

}  // namespace
}  // namespace locus::calibrate
