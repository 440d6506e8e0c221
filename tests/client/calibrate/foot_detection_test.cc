// The foot's marker is found in the reflectance image and placed in 3-D
// from the ranges, against the simulator's truth.

#include "client/calibrate/foot_detection.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/calibration_rig.h"
#include "tests/support/status_matchers.h"

namespace locus::calibrate {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

Eigen::Vector3d TruthInSensor(const sim::CalibrationRig& rig, const Eigen::Vector3d& foot_in_body) {
  return rig.options().true_sensor_in_body.inverse() * foot_in_body;
}

TEST(FootDetection, FindsTheMarkersCentreWithoutNoise) {
  sim::CalibrationRigOptions options;
  options.range_noise_sigma_m = 0.0;
  const sim::CalibrationRig rig(options);
  for (const Eigen::Vector3d& foot :
       {Eigen::Vector3d(1.5, 0.0, -1.2), Eigen::Vector3d(2.3, 0.7, -0.8),
        Eigen::Vector3d(1.4, -0.8, -1.5)}) {
    absl::StatusOr<FootDetection> found = DetectFoot(rig.FrameWithFootAt(foot, 1));
    ASSERT_THAT(found, IsOk());
    EXPECT_GT(found->blob_pixels, 50);
    EXPECT_LT((found->marker_in_sensor_m - TruthInSensor(rig, foot)).norm(), 0.01)
        << foot.transpose();
  }
}

TEST(FootDetection, StaysCloseAtThePapersRangeNoise) {
  sim::CalibrationRigOptions options;
  options.range_noise_sigma_m = 0.10;
  const sim::CalibrationRig rig(options);
  const Eigen::Vector3d foot(1.8, 0.3, -1.1);
  absl::StatusOr<FootDetection> found = DetectFoot(rig.FrameWithFootAt(foot, 7));
  ASSERT_THAT(found, IsOk());
  EXPECT_LT((found->marker_in_sensor_m - TruthInSensor(rig, foot)).norm(), 0.05);
}

TEST(FootDetection, AFootOutOfViewIsNotFound) {
  const sim::CalibrationRig rig(sim::CalibrationRigOptions{});
  EXPECT_THAT(DetectFoot(rig.FrameWithFootAt(Eigen::Vector3d(-1.0, 0.0, -1.0), 1)),
              StatusIs(absl::StatusCode::kNotFound));
}

}  // namespace
}  // namespace locus::calibrate
