#include "core/preprocessing/leg_mask.h"

#include "core/preprocessing/pixel_rejection.h"

#include <cmath>

#include "gtest/gtest.h"

namespace locus::core {
namespace {

// Sensor = body (identity mount): a leg across the boresight 3 m ahead.
RangeFrame FrameWithLegAhead() {
  RangeFrame frame;
  for (int i = 0; i < kLegCount; ++i) {
    frame.robot.legs[i].foot_in_body_m = Eigen::Vector3d(-1.0, 0.0, 0.0);  // behind
  }
  frame.robot.legs[0].foot_in_body_m = Eigen::Vector3d(3.0, 0.0, -1.0);
  return frame;
}

LegMaskOptions Options() {
  LegMaskOptions options;
  options.enabled = true;
  for (int i = 0; i < kLegCount; ++i) options.geometry.hip_in_body_m[i] = Eigen::Vector3d(-1.0, 0.0, 0.0);
  options.geometry.hip_in_body_m[0] = Eigen::Vector3d(3.0, 0.0, 1.0);
  options.geometry.radius_m = 0.1;
  options.margin_m = 0.0;
  options.margin_px = 0.0;
  return options;
}

TEST(LegMask, MasksTheProjectedCapsule) {
  const RangeFrame frame = FrameWithLegAhead();
  const cv::Mat1b mask = LegMask(Options(), frame);
  // A vertical bar through the image centre, 0.2 m wide at 3 m: about
  // 0.2 / 3 rad / (60 deg / 256) = 16 pixels.
  EXPECT_EQ(mask(128, 128), 255);
  EXPECT_EQ(mask(128, 100), 0);
  int width = 0;
  for (int c = 0; c < 256; ++c) width += mask(128, c) != 0;
  EXPECT_NEAR(width, 16, 2);
  // The leg spans +-1 m vertically at 3 m: +-18 degrees, well inside.
  EXPECT_EQ(mask(60, 128), 255);
  EXPECT_EQ(mask(5, 128), 0);
}

TEST(LegMask, MarginWidensTheMask) {
  const RangeFrame frame = FrameWithLegAhead();
  LegMaskOptions options = Options();
  options.margin_px = 2.0;
  const cv::Mat1b mask = LegMask(options, frame);
  int width = 0;
  for (int c = 0; c < 256; ++c) width += mask(128, c) != 0;
  EXPECT_NEAR(width, 20, 2);
}

TEST(LegMask, RejectsOnlyWhenEnabled) {
  const RangeFrame frame = FrameWithLegAhead();
  cv::Mat1f range(256, 256, 4.0f);
  LegMaskOptions options = Options();
  options.enabled = false;
  EXPECT_EQ(RejectLegs(options, frame, &range, nullptr), 0);
  options.enabled = true;
  cv::Mat1b reason = cv::Mat1b::zeros(256, 256);
  EXPECT_GT(RejectLegs(options, frame, &range, &reason), 1000);
  EXPECT_TRUE(std::isnan(range(128, 128)));
  EXPECT_EQ(reason(128, 128), static_cast<uint8_t>(PixelRejection::kRobotLeg));
}

TEST(LegMask, LegBehindTheSensorIsNotMasked) {
  RangeFrame frame;
  for (int i = 0; i < kLegCount; ++i) frame.robot.legs[i].foot_in_body_m = Eigen::Vector3d(-3, 0, -1);
  LegMaskOptions options = Options();
  options.geometry.hip_in_body_m[0] = Eigen::Vector3d(-3.0, 0.0, 1.0);
  EXPECT_EQ(cv::countNonZero(LegMask(options, frame)), 0);
}

}  // namespace
}  // namespace locus::core
