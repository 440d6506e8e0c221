#include "core/preprocessing/leg_mask.h"

#include <cmath>

#include "core/preprocessing/pixel_rejection.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

LegState Leg(const Eigen::Vector3d& foot, const Eigen::Vector3d& hip = Eigen::Vector3d::Zero(),
             double radius_m = 0.0) {
  LegState leg;
  leg.foot_in_body_m = foot;
  leg.hip_in_body_m = hip;
  leg.radius_m = radius_m;
  return leg;
}

// Sensor = body (identity mount): a leg across the boresight 3 m ahead.
RangeFrame FrameWithLegAhead() {
  RangeFrame frame;
  frame.robot.legs.resize(6);
  for (LegState& leg : frame.robot.legs) {
    leg.foot_in_body_m = Eigen::Vector3d(-1.0, 0.0, 0.0);  // behind
  }
  frame.robot.legs[0].foot_in_body_m = Eigen::Vector3d(3.0, 0.0, -1.0);
  return frame;
}

LegMaskOptions Options() {
  LegMaskOptions options;
  options.enabled = true;
  options.geometry.hip_in_body_m.assign(6, Eigen::Vector3d(-1.0, 0.0, 0.0));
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
  frame.robot.legs.assign(6, Leg(Eigen::Vector3d(-3, 0, -1)));
  LegMaskOptions options = Options();
  options.geometry.hip_in_body_m[0] = Eigen::Vector3d(-3.0, 0.0, 1.0);
  EXPECT_EQ(cv::countNonZero(LegMask(options, frame)), 0);
}

TEST(LegMask, AFrameWithNoLegsMasksNothing) {
  RangeFrame frame;
  EXPECT_EQ(cv::countNonZero(LegMask(Options(), frame)), 0);
  cv::Mat1f range(256, 256, 4.0f);
  EXPECT_EQ(RejectLegs(Options(), frame, &range, nullptr), 0);
}

TEST(LegMask, LegsBeyondTheConfiguredOnesAreNotMaskedWithoutTheirOwnGeometry) {
  // A leg ahead as leg 6: the configuration names legs 0..5 only.
  RangeFrame frame = FrameWithLegAhead();
  frame.robot.legs[0].foot_in_body_m = Eigen::Vector3d(-1.0, 0.0, 0.0);
  frame.robot.legs.push_back(Leg(Eigen::Vector3d(3.0, 0.0, -1.0)));
  LegMaskOptions options = Options();
  options.geometry.hip_in_body_m[0] = Eigen::Vector3d(-1.0, 0.0, 0.0);  // behind, as its foot
  EXPECT_EQ(cv::countNonZero(LegMask(options, frame)), 0);
  // With its own geometry it is masked, the configuration on or off.
  frame.robot.legs[6].hip_in_body_m = Eigen::Vector3d(3.0, 0.0, 1.0);
  frame.robot.legs[6].radius_m = 0.1;
  const cv::Mat1b mask = LegMask(options, frame);
  EXPECT_EQ(mask(128, 128), 255);
  options.enabled = false;
  cv::Mat1f range(256, 256, 4.0f);
  EXPECT_GT(RejectLegs(options, frame, &range, nullptr), 1000);
}

TEST(LegMask, AQuadrupedsFourLegsAreMaskedWithTheirOwnGeometry) {
  // Four legs 3 m ahead, 0.6 m apart sideways, each a 5 cm capsule: four
  // bars across the image, none between them.
  RangeFrame frame;
  for (const double y : {-0.9, -0.3, 0.3, 0.9}) {
    frame.robot.legs.push_back(
        Leg(Eigen::Vector3d(3.0, y, -1.0), Eigen::Vector3d(3.0, y, 1.0), 0.05));
  }
  LegMaskOptions options;  // off: the frame's own geometry applies
  options.margin_m = 0.0;
  options.margin_px = 0.0;
  const cv::Mat1b mask = LegMask(options, frame);
  int bars = 0;
  for (int c = 1; c < 256; ++c) bars += mask(128, c) != 0 && mask(128, c - 1) == 0;
  EXPECT_EQ(bars, 4);
  EXPECT_EQ(mask(128, 128), 0);  // between the two inner legs
}

}  // namespace
}  // namespace locus::core
