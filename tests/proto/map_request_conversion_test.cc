#include <string>

#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/support/status_matchers.h"

namespace locus::proto {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

v1::MapRequest Parse(const std::string& text) {
  v1::MapRequest request;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &request)) << text;
  return request;
}

constexpr char kSquare[] = R"pb(
  polygon { x_m: 0 y_m: 0 }
  polygon { x_m: 2 y_m: 0 }
  polygon { x_m: 2 y_m: 2 }
  polygon { x_m: 0 y_m: 2 }
)pb";

TEST(MapRequestConversionTest, ValidWorldRequestIsParsed) {
  const v1::MapRequest request = Parse(std::string(kSquare) + R"pb(
    resolution_m: 0.1
    reference_frame: REFERENCE_FRAME_WORLD
    band { min_m: -1 max_m: 2.5 }
    max_images: 3
    source_id: "scanner-a"
  )pb");
  const absl::StatusOr<ParsedMapRequest> parsed = MapRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  ASSERT_EQ(parsed->spec.polygon.vertices_m.size(), 4u);
  EXPECT_EQ(parsed->spec.polygon.vertices_m[2], Eigen::Vector2d(2.0, 2.0));
  EXPECT_EQ(parsed->spec.resolution_m, 0.1);
  EXPECT_TRUE(parsed->spec.map_in_world.isApprox(core::Pose3::Identity()));
  ASSERT_TRUE(parsed->spec.band.has_value());
  EXPECT_EQ(parsed->spec.band->min_m, -1.0);
  EXPECT_EQ(parsed->spec.band->max_m, 2.5);
  EXPECT_EQ(parsed->spec.max_images, 3);
  EXPECT_EQ(parsed->reference_frame, v1::REFERENCE_FRAME_WORLD);
  EXPECT_EQ(parsed->policy, v1::MAP_POLICY_NEWEST);  // unspecified -> NEWEST
  EXPECT_EQ(parsed->spec.policy, core::MapPolicy::kNewest);
  EXPECT_EQ(parsed->source_id, "scanner-a");
}

TEST(MapRequestConversionTest, UnsetBandIsAbsent) {
  const absl::StatusOr<ParsedMapRequest> parsed =
      MapRequestFromProto(Parse(std::string(kSquare) +
                                "resolution_m: 0.5 reference_frame: REFERENCE_FRAME_BODY_CURRENT "
                                "policy: MAP_POLICY_FUSED"));
  ASSERT_THAT(parsed, IsOk());
  EXPECT_FALSE(parsed->spec.band.has_value());
  EXPECT_EQ(parsed->policy, v1::MAP_POLICY_FUSED);
  EXPECT_EQ(parsed->spec.policy, core::MapPolicy::kFused);
  EXPECT_EQ(parsed->reference_frame, v1::REFERENCE_FRAME_BODY_CURRENT);
}

TEST(MapRequestConversionTest, CustomFrameTakesPoseInWorld) {
  const absl::StatusOr<ParsedMapRequest> parsed =
      MapRequestFromProto(Parse(std::string(kSquare) + R"pb(
        resolution_m: 0.25
        reference_frame: REFERENCE_FRAME_CUSTOM
        pose_in_world {
          translation_m { x: 1 y: 2 z: 3 }
          rotation { w: 0.7071067811865476 z: 0.7071067811865476 }
        }
      )pb"));
  ASSERT_THAT(parsed, IsOk());
  EXPECT_TRUE(parsed->spec.map_in_world.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((parsed->spec.map_in_world.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY()));
}

TEST(MapRequestConversionTest, PolygonWithFewerThanThreeVerticesIsInvalidArgument) {
  const v1::MapRequest request = Parse(R"pb(
    polygon { x_m: 0 y_m: 0 }
    polygon { x_m: 1 y_m: 0 }
    resolution_m: 0.1
    reference_frame: REFERENCE_FRAME_WORLD
  )pb");
  EXPECT_THAT(MapRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("polygon")));
}

TEST(MapRequestConversionTest, NonFiniteVertexIsInvalidArgumentNamingPolygon) {
  v1::MapRequest request =
      Parse(std::string(kSquare) + "resolution_m: 0.1 reference_frame: REFERENCE_FRAME_WORLD");
  request.mutable_polygon(1)->set_x_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(MapRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("polygon")));
}

TEST(MapRequestConversionTest, ResolutionNotPositiveIsInvalidArgumentNamingField) {
  for (const double resolution_m : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity()}) {
    v1::MapRequest request = Parse(std::string(kSquare) + "reference_frame: REFERENCE_FRAME_WORLD");
    request.set_resolution_m(resolution_m);
    EXPECT_THAT(MapRequestFromProto(request),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("resolution_m:")))
        << resolution_m;
  }
}

TEST(MapRequestConversionTest, UnspecifiedReferenceFrameIsInvalidArgument) {
  EXPECT_THAT(MapRequestFromProto(Parse(std::string(kSquare) + "resolution_m: 0.1")),
              StatusIs(absl::StatusCode::kInvalidArgument, "reference_frame: must be set"));
}

TEST(MapRequestConversionTest, UnknownReferenceFrameValueIsInvalidArgument) {
  v1::MapRequest request = Parse(std::string(kSquare) + "resolution_m: 0.1");
  request.set_reference_frame(static_cast<v1::ReferenceFrame>(77));
  EXPECT_THAT(MapRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("reference_frame:")));
}

TEST(MapRequestConversionTest, BodyAtAndCustomRequirePoseInWorld) {
  for (const char* frame : {"REFERENCE_FRAME_BODY_AT", "REFERENCE_FRAME_CUSTOM"}) {
    EXPECT_THAT(MapRequestFromProto(
                    Parse(std::string(kSquare) + "resolution_m: 0.1 reference_frame: " + frame)),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("pose_in_world:")))
        << frame;
  }
}

TEST(MapRequestConversionTest, ZeroQuaternionPoseInWorldIsInvalidArgument) {
  EXPECT_THAT(MapRequestFromProto(Parse(std::string(kSquare) + R"pb(
                resolution_m: 0.1
                reference_frame: REFERENCE_FRAME_BODY_AT
                pose_in_world { translation_m { x: 1 } }
              )pb")),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("pose_in_world.rotation:")));
}

TEST(MapRequestConversionTest, DisorderedOrNonFiniteBandIsInvalidArgumentNamingBand) {
  const std::string base =
      std::string(kSquare) + "resolution_m: 0.1 reference_frame: REFERENCE_FRAME_WORLD ";
  EXPECT_THAT(MapRequestFromProto(Parse(base + "band { min_m: 2 max_m: 1 }")),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("band:")));
  EXPECT_THAT(MapRequestFromProto(Parse(base + "band { min_m: 1 max_m: 1 }")),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("band:")));
  // A set but all-default band is [0, 0]: present, hence refused.
  EXPECT_THAT(MapRequestFromProto(Parse(base + "band {}")),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("band:")));
  v1::MapRequest request = Parse(base + "band { min_m: 0 max_m: 1 }");
  request.mutable_band()->set_max_m(std::numeric_limits<double>::infinity());
  EXPECT_THAT(MapRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("band")));
}

TEST(MapRequestConversionTest, UnknownPolicyIsInvalidArgument) {
  v1::MapRequest request =
      Parse(std::string(kSquare) + "resolution_m: 0.1 reference_frame: REFERENCE_FRAME_WORLD");
  request.set_policy(static_cast<v1::MapPolicy>(9));
  EXPECT_THAT(MapRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("policy:")));
}

}  // namespace
}  // namespace locus::proto
