#include "client/map_json.h"

#include <string>

#include "core/elevation_map.h"
#include "core/grid_geometry.h"
#include "core/pose.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/client/synthetic_map.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::client::testing::SyntheticMap;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(MapJson, HoldsGeometryLabelCountsAndStatistics) {
  const core::ElevationMap map = SyntheticMap();
  // 8 + 24 - 2 KNOWN, 8 + 1 OCCLUDED, 8 + 1 UNKNOWN.
  ASSERT_EQ(map.stats.cells_known, 30);
  const std::string json = ElevationMapToJson(map, v1::REFERENCE_FRAME_WORLD);
  EXPECT_THAT(json,
              HasSubstr("\"label_counts\": {\"unknown\": 9, \"occluded\": 9, \"known\": 30}"));
  EXPECT_THAT(json, HasSubstr("\"rows\": 6"));
  EXPECT_THAT(json, HasSubstr("\"cols\": 8"));
  EXPECT_THAT(json, HasSubstr("\"resolution_m\": 0.1"));
  EXPECT_THAT(json, HasSubstr("\"origin_m\": {\"x\": -0.4, \"y\": -0.3}"));
  EXPECT_THAT(json, HasSubstr("\"reference_frame\": \"REFERENCE_FRAME_WORLD\""));
  EXPECT_THAT(json, HasSubstr("\"rotation\": {\"w\": 1, \"x\": 0, \"y\": 0, \"z\": 0}"));
  EXPECT_THAT(json, HasSubstr("\"images_examined\": 4"));
  EXPECT_THAT(json, HasSubstr("\"images_skipped\": 2"));
  EXPECT_THAT(json, HasSubstr("\"subimages_used\": 3"));
  EXPECT_THAT(json, HasSubstr("\"cells_known\": 30"));
  EXPECT_THAT(json, HasSubstr("\"compute_ms\": 12.5"));
  EXPECT_THAT(json, HasSubstr("\"upper_bound_m\": {\"min\": 0.9"));
  EXPECT_THAT(json, ::testing::Not(HasSubstr("nan")));
  EXPECT_THAT(json, ::testing::Not(HasSubstr("inf")));
}

TEST(MapJson, EmptySummariesAreNull) {
  core::GridGeometry grid;
  grid.resolution_m = 0.5;
  grid.rows = 2;
  grid.cols = 2;
  const std::string json =
      ElevationMapToJson(core::ElevationMap::AllUnknown(grid, core::Pose3::Identity()),
                         v1::REFERENCE_FRAME_BODY_CURRENT);
  EXPECT_THAT(json, HasSubstr("\"elevation_m\": {\"min\": null, \"max\": null, \"mean\": null, "
                              "\"cells\": 0}"));
  EXPECT_THAT(json, HasSubstr("\"REFERENCE_FRAME_BODY_CURRENT\""));
}

TEST(MapJson, StringsAreEscaped) {
  EXPECT_EQ(JsonString("plain"), "\"plain\"");
  EXPECT_EQ(JsonString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(JsonString("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(JsonString(std::string("\x01", 1)), "\"\\u0001\"");
}

TEST(MapJson, UnwritablePathIsAFailedPreconditionNamingIt) {
  EXPECT_THAT(
      WriteElevationMapJson(SyntheticMap(), v1::REFERENCE_FRAME_WORLD, "/nonexistent-dir/m.json"),
      StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("/nonexistent-dir")));
}

}  // namespace
}  // namespace locus::client
