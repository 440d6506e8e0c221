#include "client/map_request_builder.h"

#include <cmath>
#include <string>
#include <utility>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::SizeIs;

TEST(PolygonFlag, ParsesVerticesInOrder) {
  auto polygon = ParsePolygonFlag("1.5,-2;10,-2;10,2;1.5,2");
  ASSERT_THAT(polygon, IsOk());
  ASSERT_THAT(*polygon, SizeIs(4));
  EXPECT_DOUBLE_EQ((*polygon)[0].x_m(), 1.5);
  EXPECT_DOUBLE_EQ((*polygon)[0].y_m(), -2.0);
  EXPECT_DOUBLE_EQ((*polygon)[2].x_m(), 10.0);
  EXPECT_DOUBLE_EQ((*polygon)[3].y_m(), 2.0);
}

TEST(PolygonFlag, AllowsSpacesExponentsAndATrailingSemicolon) {
  auto polygon = ParsePolygonFlag(" 0, 0 ; 1e1 ,0; 10 , -2.5e-1 ; ");
  ASSERT_THAT(polygon, IsOk());
  ASSERT_THAT(*polygon, SizeIs(3));
  EXPECT_DOUBLE_EQ((*polygon)[1].x_m(), 10.0);
  EXPECT_DOUBLE_EQ((*polygon)[2].y_m(), -0.25);
}

TEST(PolygonFlag, TooFewVerticesStillParseTheServerChecksTheCount) {
  auto two = ParsePolygonFlag("0,0;1,1");
  ASSERT_THAT(two, IsOk());
  EXPECT_THAT(*two, SizeIs(2));
  auto one = ParsePolygonFlag("3,4");
  ASSERT_THAT(one, IsOk());
  EXPECT_THAT(*one, SizeIs(1));
}

TEST(PolygonFlag, MalformedTextIsRefusedNamingTheFlag) {
  for (const std::string text : {"", "   ", "0,0;1,x;1,1", "0,0;1;1,1", "0,0;1,1,1;2,2", "0,0;;1,1",
                                 "a,b;c,d;e,f", "0,0;1,nan;1,1", "0,0;inf,1;1,1", "0,0;1,1e999;2,2",
                                 "0,0;1,1 2;3,3", "0,0;,1;1,1", "0.0.1,0;1,1;2,2"}) {
    EXPECT_THAT(ParsePolygonFlag(text),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--polygon")))
        << "text: \"" << text << "\"";
  }
}

TEST(PolygonFlag, ErrorNamesTheVertex) {
  EXPECT_THAT(ParsePolygonFlag("0,0;1,0;1,oops"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       ::testing::AllOf(HasSubstr("vertex 3"), HasSubstr("1,oops"))));
}

TEST(FrameFlag, EveryReferenceFrameOfTheApi) {
  for (const auto& [text, frame] :
       {std::pair<std::string, v1::ReferenceFrame>{"world", v1::REFERENCE_FRAME_WORLD},
        {"body", v1::REFERENCE_FRAME_BODY_CURRENT},
        {"body_at", v1::REFERENCE_FRAME_BODY_AT},
        {"Body-At", v1::REFERENCE_FRAME_BODY_AT},
        {"custom", v1::REFERENCE_FRAME_CUSTOM},
        {"World", v1::REFERENCE_FRAME_WORLD},
        {" BODY ", v1::REFERENCE_FRAME_BODY_CURRENT}}) {
    auto parsed = ParseFrameFlag(text);
    ASSERT_THAT(parsed, IsOk()) << text;
    EXPECT_EQ(*parsed, frame) << text;
  }
}

TEST(FrameFlag, OthersAreRefusedNamingTheFlag) {
  for (const std::string text : {"", "sensor", "bodyat", "worlds", "1"}) {
    EXPECT_THAT(ParseFrameFlag(text),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--frame")))
        << text;
  }
}

TEST(BuildMapRequest, FillsEveryField) {
  MapRequestFlags flags;
  flags.polygon = "0,0;2,0;2,1";
  flags.frame = "body";
  flags.resolution_m = 0.05;
  flags.max_images = 7;
  flags.source_id = "sim-field-s1";
  auto request = BuildMapRequest(flags);
  ASSERT_THAT(request, IsOk());
  EXPECT_EQ(request->polygon_size(), 3);
  EXPECT_DOUBLE_EQ(request->polygon(1).x_m(), 2.0);
  EXPECT_EQ(request->reference_frame(), v1::REFERENCE_FRAME_BODY_CURRENT);
  EXPECT_DOUBLE_EQ(request->resolution_m(), 0.05);
  EXPECT_EQ(request->max_images(), 7u);
  EXPECT_EQ(request->policy(), v1::MAP_POLICY_NEWEST);
  EXPECT_EQ(request->source_id(), "sim-field-s1");
}

TEST(BuildMapRequest, BodyAtAndCustomTakeAPoseAndOnlyThey) {
  MapRequestFlags flags;
  flags.polygon = "0,0;2,0;2,1";
  flags.resolution_m = 0.05;
  flags.policy = "fused";
  flags.frame = "body_at";
  flags.pose = "1.5,-2,0.25,90";
  auto request = BuildMapRequest(flags);
  ASSERT_THAT(request, IsOk());
  EXPECT_EQ(request->reference_frame(), v1::REFERENCE_FRAME_BODY_AT);
  EXPECT_EQ(request->policy(), v1::MAP_POLICY_FUSED);
  EXPECT_DOUBLE_EQ(request->pose_in_world().translation_m().x(), 1.5);
  EXPECT_DOUBLE_EQ(request->pose_in_world().translation_m().y(), -2.0);
  EXPECT_DOUBLE_EQ(request->pose_in_world().translation_m().z(), 0.25);
  // 90 degrees about +z.
  EXPECT_NEAR(request->pose_in_world().rotation().w(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(request->pose_in_world().rotation().z(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(request->pose_in_world().rotation().x(), 0.0);

  flags.frame = "custom";
  EXPECT_THAT(BuildMapRequest(flags), IsOk());
  flags.pose = "";
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--pose: required")));
  for (const std::string bad : {"1,2,3", "1,2,3,x", "1,2,3,4,5", "1,2,nan,0"}) {
    flags.pose = bad;
    EXPECT_THAT(BuildMapRequest(flags),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--pose")))
        << bad;
  }
  flags.frame = "world";
  flags.pose = "0,0,0,0";
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--pose: only")));
  flags.pose = "";
  flags.policy = "average";
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--policy")));
}

TEST(BuildMapRequest, RefusesBadNumbersNamingTheFlag) {
  MapRequestFlags flags;
  flags.polygon = "0,0;2,0;2,1";
  flags.frame = "world";
  flags.resolution_m = 0.0;
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--resolution")));
  flags.resolution_m = -0.1;
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--resolution")));
  flags.resolution_m = 0.1;
  flags.max_images = -1;
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--max-images")));
  flags.max_images = 0;
  flags.frame = "moon";
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--frame")));
  flags.frame = "world";
  flags.polygon = "0,0;x,0;2,1";
  EXPECT_THAT(BuildMapRequest(flags),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--polygon")));
}

}  // namespace
}  // namespace locus::client
