#include <cmath>
#include <cstdint>
#include <string>

#include "core/pose.h"
#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/field_comparator.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::proto {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeTestFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

void ExpectPosesEqual(const core::Pose3& a, const core::Pose3& b) {
  EXPECT_TRUE(a.matrix().isApprox(b.matrix(), 1e-12)) << a.matrix() << "\nvs\n" << b.matrix();
}

v1::Frame WireFrame(int rows = 24, int cols = 40) {
  v1::Frame wire;
  FrameToProto(MakeTestFrame("scanner-a", 42, 1'700'000'000'123'456'789, rows, cols), &wire);
  return wire;
}

TEST(FrameConversionTest, RoundTripPreservesEveryField) {
  const core::RangeFrame frame = MakeTestFrame("scanner-a", 42, 1'700'000'000'123'456'789);
  v1::Frame wire;
  FrameToProto(frame, &wire);
  const absl::StatusOr<core::RangeFrame> decoded = FrameFromProto(wire);
  ASSERT_THAT(decoded, IsOk());

  EXPECT_EQ(decoded->source_id, frame.source_id);
  EXPECT_EQ(decoded->frame_id, frame.frame_id);
  EXPECT_EQ(decoded->acquired_ns, frame.acquired_ns);
  EXPECT_EQ(decoded->scanner.rows, frame.scanner.rows);
  EXPECT_EQ(decoded->scanner.cols, frame.scanner.cols);
  EXPECT_EQ(decoded->scanner.azimuth_fov_rad, frame.scanner.azimuth_fov_rad);
  EXPECT_EQ(decoded->scanner.elevation_fov_rad, frame.scanner.elevation_fov_rad);
  EXPECT_EQ(decoded->conversion.offset_m, frame.conversion.offset_m);
  EXPECT_EQ(decoded->conversion.scale_m_per_count, frame.conversion.scale_m_per_count);
  EXPECT_EQ(decoded->conversion.ambiguity_interval_m, frame.conversion.ambiguity_interval_m);
  EXPECT_EQ(decoded->conversion.range_stddev_m, frame.conversion.range_stddev_m);
  EXPECT_EQ(decoded->range_counts, frame.range_counts);
  EXPECT_EQ(decoded->reflectance, frame.reflectance);
  ExpectPosesEqual(decoded->robot.body_in_world, frame.robot.body_in_world);
  ASSERT_EQ(decoded->robot.legs.size(), frame.robot.legs.size());
  for (std::size_t leg = 0; leg < frame.robot.legs.size(); ++leg) {
    EXPECT_EQ(decoded->robot.legs[leg].foot_in_body_m, frame.robot.legs[leg].foot_in_body_m);
    EXPECT_EQ(decoded->robot.legs[leg].in_contact, frame.robot.legs[leg].in_contact);
  }
  ExpectPosesEqual(decoded->sensor_in_body, frame.sensor_in_body);
  ExpectPosesEqual(decoded->sensor_in_world, frame.sensor_in_world);
  EXPECT_EQ(decoded->sensor_temperature_c, frame.sensor_temperature_c);

  // And back again: the wire message is reproduced (quaternions to rounding:
  // decoding renormalises them).
  v1::Frame again;
  FrameToProto(*decoded, &again);
  google::protobuf::util::DefaultFieldComparator comparator;
  comparator.set_float_comparison(google::protobuf::util::DefaultFieldComparator::APPROXIMATE);
  comparator.SetDefaultFractionAndMargin(1e-14, 1e-14);
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_field_comparator(&comparator);
  std::string differences;
  differencer.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differencer.Compare(wire, again)) << differences;
  EXPECT_EQ(again.range_counts(), wire.range_counts());
  EXPECT_EQ(again.reflectance(), wire.reflectance());
}

TEST(FrameConversionTest, SamplesArePackedLittleEndianRowMajor) {
  core::RangeFrame frame = MakeTestFrame("s", 1, 0, 2, 3);
  frame.range_counts = {0x0123, 0x0456, 0x0789, 0x0ABC, 0x0DEF, 0x0FFF};
  v1::Frame wire;
  FrameToProto(frame, &wire);
  ASSERT_EQ(wire.range_counts().size(), 12u);
  EXPECT_EQ(static_cast<uint8_t>(wire.range_counts()[0]), 0x23);
  EXPECT_EQ(static_cast<uint8_t>(wire.range_counts()[1]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(wire.range_counts()[10]), 0xFF);
  EXPECT_EQ(static_cast<uint8_t>(wire.range_counts()[11]), 0x0F);
}

TEST(FrameConversionTest, WrongRangeCountsLengthIsInvalidArgumentNamingField) {
  v1::Frame wire = WireFrame(256, 256);
  wire.set_range_counts(std::string(100, '\0'));
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "range_counts: expected 131072 bytes (2 x 256 x 256), got 100"));
}

TEST(FrameConversionTest, WrongReflectanceLengthIsInvalidArgumentNamingField) {
  v1::Frame wire = WireFrame();
  wire.mutable_reflectance()->push_back('\0');  // one byte too many
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "reflectance: expected 1920 bytes (2 x 24 x 40), got 1921"));
}

TEST(FrameConversionTest, MissingMessagesAreInvalidArgumentNamingThem) {
  struct Case {
    const char* field;
    void (*clear)(v1::Frame*);
  };
  const Case cases[] = {
      {"scanner", [](v1::Frame* f) { f->clear_scanner(); }},
      {"range_conversion", [](v1::Frame* f) { f->clear_range_conversion(); }},
      {"robot", [](v1::Frame* f) { f->clear_robot(); }},
      {"robot.body_in_world", [](v1::Frame* f) { f->mutable_robot()->clear_body_in_world(); }},
      {"sensor_in_body", [](v1::Frame* f) { f->clear_sensor_in_body(); }},
      {"sensor_in_world", [](v1::Frame* f) { f->clear_sensor_in_world(); }},
  };
  for (const Case& c : cases) {
    v1::Frame wire = WireFrame();
    c.clear(&wire);
    EXPECT_THAT(FrameFromProto(wire), StatusIs(absl::StatusCode::kInvalidArgument,
                                               StartsWith(std::string(c.field) + ":")))
        << c.field;
  }
}

TEST(FrameConversionTest, AnyNumberOfLegsUpToTheMaximumDecodes) {
  for (const int legs : {0, 1, 4, 6, core::kMaxLegCount}) {
    v1::Frame wire = WireFrame();
    wire.mutable_robot()->clear_legs();
    for (int i = 0; i < legs; ++i) {
      v1::LegState* leg = wire.mutable_robot()->add_legs();
      leg->mutable_foot_in_body_m()->set_x(0.1 * i);
      leg->mutable_foot_in_body_m()->set_z(-1.0);
      leg->set_in_contact(i % 2 == 0);
      if (i > 0) leg->mutable_hip_in_body_m()->set_x(0.1 * i);
      leg->set_radius_m(i == 1 ? 0.05 : 0.0);
    }
    const absl::StatusOr<core::RangeFrame> decoded = FrameFromProto(wire);
    ASSERT_THAT(decoded, IsOk()) << legs;
    ASSERT_EQ(decoded->robot.legs.size(), static_cast<std::size_t>(legs));
    if (legs > 1) {
      EXPECT_EQ(decoded->robot.legs[1].radius_m, 0.05);
      EXPECT_TRUE(decoded->robot.legs[1].has_geometry());
      EXPECT_FALSE(decoded->robot.legs[0].has_geometry());
      EXPECT_EQ(decoded->robot.legs[1].foot_in_body_m, Eigen::Vector3d(0.1, 0.0, -1.0));
    }
    v1::Frame again;
    FrameToProto(*decoded, &again);
    ASSERT_EQ(again.robot().legs_size(), legs);
    for (int i = 0; i < legs; ++i) {
      EXPECT_EQ(again.robot().legs(i).SerializeAsString(), wire.robot().legs(i).SerializeAsString())
          << legs << " legs, leg " << i;
    }
  }
}

TEST(FrameConversionTest, MoreLegsThanTheMaximumIsInvalidArgument) {
  v1::Frame wire = WireFrame();
  while (wire.robot().legs_size() <= core::kMaxLegCount) wire.mutable_robot()->add_legs();
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("robot.legs: at most 16")));
}

TEST(FrameConversionTest, LegWhoseFootOrGeometryIsNotFiniteIsRefusedNamingTheField) {
  v1::Frame wire = WireFrame();
  wire.mutable_robot()->mutable_legs(2)->mutable_foot_in_body_m()->set_y(NAN);
  EXPECT_THAT(FrameFromProto(wire), StatusIs(absl::StatusCode::kInvalidArgument,
                                             StartsWith("robot.legs[2].foot_in_body_m")));
  wire = WireFrame();
  wire.mutable_robot()->mutable_legs(1)->mutable_hip_in_body_m()->set_z(INFINITY);
  EXPECT_THAT(FrameFromProto(wire), StatusIs(absl::StatusCode::kInvalidArgument,
                                             StartsWith("robot.legs[1].hip_in_body_m")));
  wire = WireFrame();
  wire.mutable_robot()->mutable_legs(0)->set_radius_m(2.0);
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("robot.legs[0].radius_m")));
}

TEST(FrameConversionTest, EmptySourceIdIsInvalidArgument) {
  v1::Frame wire = WireFrame();
  wire.clear_source_id();
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("source_id:")));
}

TEST(FrameConversionTest, SampleAbove12BitsIsInvalidArgumentNamingField) {
  v1::Frame wire = WireFrame();
  (*wire.mutable_range_counts())[1] = 0x10;  // sample 0 = 0x10xx > 4095
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("range_counts:")));
}

TEST(FrameConversionTest, InvalidScannerIsInvalidArgumentNamingField) {
  v1::Frame wire = WireFrame();
  wire.mutable_scanner()->set_rows(1);
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("scanner.rows:")));
  wire.mutable_scanner()->set_rows(0xFFFFFFFFu);
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("scanner.rows:")));
}

TEST(FrameConversionTest, SensorInWorldDisagreeingWithCompositionIsInvalidArgument) {
  v1::Frame wire = WireFrame();
  wire.mutable_sensor_in_world()->mutable_translation_m()->set_z(
      wire.sensor_in_world().translation_m().z() + 0.01);
  EXPECT_THAT(FrameFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("sensor_in_world:")));
}

TEST(PoseConversionTest, AllZeroQuaternionIsRefusedNamingField) {
  v1::Pose pose;
  pose.mutable_translation_m()->set_x(1.0);
  EXPECT_THAT(PoseFromProto(pose, "pose_in_world"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("pose_in_world.rotation:")));
}

TEST(PoseConversionTest, SlightlyOffUnitQuaternionIsNormalised) {
  v1::Pose pose;
  pose.mutable_rotation()->set_w(1.0004);
  pose.mutable_translation_m()->set_y(2.0);
  const absl::StatusOr<core::Pose3> decoded = PoseFromProto(pose, "p");
  ASSERT_THAT(decoded, IsOk());
  EXPECT_TRUE(decoded->linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  EXPECT_EQ(decoded->translation(), Eigen::Vector3d(0.0, 2.0, 0.0));
}

TEST(PoseConversionTest, QuaternionFarFromUnitIsRefusedNamingField) {
  v1::Pose pose;
  pose.mutable_rotation()->set_w(0.5);
  EXPECT_THAT(PoseFromProto(pose, "sensor_in_body"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("sensor_in_body.rotation:")));
}

TEST(PoseConversionTest, NonFiniteTranslationIsRefusedNamingField) {
  v1::Pose pose;
  pose.mutable_rotation()->set_w(1.0);
  pose.mutable_translation_m()->set_z(std::numeric_limits<double>::infinity());
  EXPECT_THAT(PoseFromProto(pose, "p"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("p.translation_m:")));
}

TEST(PoseConversionTest, RoundTripPreservesPose) {
  const core::Pose3 pose = core::PoseFromTranslationRpy({1.0, -2.0, 3.0}, 0.3, -0.2, 2.9);
  v1::Pose wire;
  PoseToProto(pose, &wire);
  const absl::StatusOr<core::Pose3> decoded = PoseFromProto(wire, "p");
  ASSERT_THAT(decoded, IsOk());
  ExpectPosesEqual(*decoded, pose);
  EXPECT_GE(wire.rotation().w(), 0.0);
}

}  // namespace
}  // namespace locus::proto
