// Every numeric field of a frame or a map request has a physical range: a
// value outside it, which could only map to nothing (or overflow), is
// refused with INVALID_ARGUMENT naming the field, never stored or served.

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/field_error.h"
#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::proto {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeTestFrame;
using ::locus::testing::StatusIs;
using ::testing::Optional;
using ::testing::StartsWith;

struct BadValue {
  std::string name;   // what is wrong, for the test's output
  std::string field;  // the wire field the refusal must name
  std::function<void(v1::Frame*)> spoil;
};

std::ostream& operator<<(std::ostream& os, const BadValue& bad) { return os << bad.name; }

v1::Frame GoodFrame() {
  v1::Frame wire;
  FrameToProto(MakeTestFrame("scanner-a", 42, 1'700'000'000'123'456'789), &wire);
  return wire;
}

std::vector<BadValue> BadFrameValues() {
  return {
      {"tiny azimuth field of view", "scanner.azimuth_fov_rad",
       [](v1::Frame* f) { f->mutable_scanner()->set_azimuth_fov_rad(5e-324); }},
      {"tiny elevation field of view", "scanner.elevation_fov_rad",
       [](v1::Frame* f) { f->mutable_scanner()->set_elevation_fov_rad(1e-9); }},
      {"field of view beyond pi", "scanner.azimuth_fov_rad",
       [](v1::Frame* f) { f->mutable_scanner()->set_azimuth_fov_rad(4.0); }},
      {"huge scale", "range_conversion.scale_m_per_count",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_scale_m_per_count(1e300); }},
      {"tiny scale", "range_conversion.scale_m_per_count",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_scale_m_per_count(1e-300); }},
      {"offset of -1e6 m", "range_conversion.offset_m",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_offset_m(-1e6); }},
      {"huge ambiguity interval", "range_conversion.ambiguity_interval_m",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_ambiguity_interval_m(1e300); }},
      {"huge range stddev", "range_conversion.range_stddev_m",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_range_stddev_m(1e300); }},
      {"negative range stddev", "range_conversion.range_stddev_m",
       [](v1::Frame* f) { f->mutable_range_conversion()->set_range_stddev_m(-0.1); }},
      {"negative acquisition time", "acquired_ns", [](v1::Frame* f) { f->set_acquired_ns(-1); }},
      {"zero acquisition time", "acquired_ns", [](v1::Frame* f) { f->set_acquired_ns(0); }},
      {"body 1e300 m away", "robot.body_in_world.translation_m",
       [](v1::Frame* f) {
         f->mutable_robot()->mutable_body_in_world()->mutable_translation_m()->set_x(1e300);
       }},
      {"scanner 1 km from the body", "sensor_in_body.translation_m",
       [](v1::Frame* f) { f->mutable_sensor_in_body()->mutable_translation_m()->set_z(1000.0); }},
      {"foot 1 km from the body", "robot.legs[2].foot_in_body_m",
       [](v1::Frame* f) {
         f->mutable_robot()->mutable_legs(2)->mutable_foot_in_body_m()->set_x(1000.0);
       }},
      {"sensor hotter than the sun's corona", "sensor_temperature_c",
       [](v1::Frame* f) { f->set_sensor_temperature_c(1e6); }},
      {"sensor below absolute zero", "sensor_temperature_c",
       [](v1::Frame* f) { f->set_sensor_temperature_c(-500.0); }},
      {"1 MiB source id with NUL and ../", "source_id",
       [](v1::Frame* f) {
         std::string id(1 << 20, 'a');
         id[10] = '\0';
         id.replace(20, 3, "../");
         f->set_source_id(id);
       }},
      {"source id with ../", "source_id", [](v1::Frame* f) { f->set_source_id("../etc"); }},
      {"source id with NUL", "source_id",
       [](v1::Frame* f) { f->set_source_id(std::string("a\0b", 3)); }},
      {"source id with a space", "source_id", [](v1::Frame* f) { f->set_source_id("a b"); }},
      {"rotation far from unit", "sensor_in_body.rotation",
       [](v1::Frame* f) { f->mutable_sensor_in_body()->mutable_rotation()->set_w(3.0); }},
  };
}

class FrameFieldLimits : public ::testing::TestWithParam<BadValue> {};

TEST_P(FrameFieldLimits, IsInvalidArgumentNamingTheField) {
  v1::Frame wire = GoodFrame();
  ASSERT_THAT(FrameFromProto(wire), IsOk());
  GetParam().spoil(&wire);
  const absl::Status status = FrameFromProto(wire).status();
  EXPECT_THAT(status,
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(GetParam().field + ":")));
  EXPECT_THAT(core::ViolatedField(status), Optional(GetParam().field));
}

INSTANTIATE_TEST_SUITE_P(BadFrames, FrameFieldLimits, ::testing::ValuesIn(BadFrameValues()),
                         [](const auto& info) { return "Case" + std::to_string(info.index); });

TEST(FrameFieldLimits, PlausibleExtremesAreAccepted) {
  v1::Frame wire = GoodFrame();
  wire.mutable_range_conversion()->set_range_stddev_m(0.0);  // a noise-free simulator
  wire.set_sensor_temperature_c(-120.0);                     // a Martian night
  wire.set_source_id("Ambler_scanner-2.left:front");
  EXPECT_THAT(FrameFromProto(wire), IsOk());
}

struct BadMapRequest {
  std::string name;
  std::string field;
  std::string text;     // merged into a valid request
  std::string polygon;  // replaces the valid square when not empty
};

std::ostream& operator<<(std::ostream& os, const BadMapRequest& bad) { return os << bad.name; }

constexpr char kSquare[] = R"pb(
  polygon { x_m: 0 y_m: 0 }
  polygon { x_m: 2 y_m: 0 }
  polygon { x_m: 2 y_m: 2 }
  polygon { x_m: 0 y_m: 2 }
)pb";

constexpr char kGoodMapRequest[] = R"pb(
  resolution_m: 0.05
  reference_frame: REFERENCE_FRAME_CUSTOM
  pose_in_world {
    translation_m { x: 1 y: 2 z: 0 }
    rotation { w: 1 }
  }
  band { min_m: -1 max_m: 2 }
)pb";

v1::MapRequest ParseMapRequest(const std::string& extra, const std::string& polygon = "") {
  v1::MapRequest request, changes;
  const std::string base = (polygon.empty() ? kSquare : polygon) + kGoodMapRequest;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(base, &request)) << base;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(extra, &changes)) << extra;
  request.MergeFrom(changes);
  return request;
}

std::string ManyVertices(int count) {
  std::string text;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * M_PI * i / count;
    text += " polygon { x_m: " + std::to_string(std::cos(angle)) +
            " y_m: " + std::to_string(std::sin(angle)) + " }";
  }
  return text;
}

std::vector<BadMapRequest> BadMapRequests() {
  return {
      {"resolution of a micrometre", "resolution_m", "resolution_m: 1e-6", ""},
      {"resolution of 1e300 m", "resolution_m", "resolution_m: 1e300", ""},
      {"vertex 1e300 m away", "polygon[0]", "",
       "polygon { x_m: 1e300 y_m: 0 } polygon { x_m: 2 y_m: 0 } polygon { x_m: 2 y_m: 2 }"},
      {"a hundred thousand vertices", "polygon", "", ManyVertices(100000)},
      {"map frame 1e300 m away", "pose_in_world.translation_m",
       "pose_in_world { translation_m { x: 1e300 } rotation { w: 1 } }", ""},
      {"band reaching 1e300 m", "band", "band { min_m: -1e300 max_m: 2 }", ""},
      {"band 100 km tall", "band", "band { min_m: -50000 max_m: 50000 }", ""},
      {"source id with ../", "source_id", "source_id: \"../x\"", ""},
  };
}

class MapRequestFieldLimits : public ::testing::TestWithParam<BadMapRequest> {};

TEST_P(MapRequestFieldLimits, IsInvalidArgumentNamingTheField) {
  ASSERT_THAT(MapRequestFromProto(ParseMapRequest("")), IsOk());
  const absl::Status status =
      MapRequestFromProto(ParseMapRequest(GetParam().text, GetParam().polygon)).status();
  EXPECT_THAT(status,
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(GetParam().field + ":")));
  EXPECT_THAT(core::ViolatedField(status), Optional(GetParam().field));
}

INSTANTIATE_TEST_SUITE_P(BadMapRequests, MapRequestFieldLimits,
                         ::testing::ValuesIn(BadMapRequests()),
                         [](const auto& info) { return "Case" + std::to_string(info.index); });

}  // namespace
}  // namespace locus::proto
