// Subimage requests and subimages on the wire: a rectangle round-trips
// exactly (NaN ranges included); bad fields are refused by name.

#include <cmath>
#include <string>

#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::proto {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

core::PreprocessedFrame TestFrame() {
  absl::StatusOr<core::PreprocessedFrame> frame =
      core::PreprocessFrame(::locus::testing::MakeTestFrame("s", 4, 99));
  EXPECT_THAT(frame, IsOk());
  return *std::move(frame);
}

TEST(SubimageConversion, RectangleRoundTripsExactly) {
  const core::PreprocessedFrame frame = TestFrame();
  const core::PixelRect rect{3, 5, 10, 20};
  v1::Subimage wire;
  SubimageToProto(frame, rect, &wire);
  EXPECT_EQ(wire.range_m().size(), 4u * 10 * 20);
  absl::StatusOr<core::Subimage> decoded = SubimageFromProto(wire);
  ASSERT_THAT(decoded, IsOk());
  const core::Subimage expected = core::CutSubimage(frame, rect);
  EXPECT_EQ(decoded->source_id, "s");
  EXPECT_EQ(decoded->frame_id, 4u);
  EXPECT_EQ(decoded->acquired_ns, 99);
  EXPECT_EQ(decoded->rect, rect);
  EXPECT_EQ(decoded->scanner.rows, frame.frame.scanner.rows);
  EXPECT_DOUBLE_EQ(decoded->scanner.elevation_fov_rad, frame.frame.scanner.elevation_fov_rad);
  EXPECT_DOUBLE_EQ(decoded->range_stddev_m, frame.frame.conversion.range_stddev_m);
  EXPECT_TRUE(decoded->sensor_in_world.isApprox(frame.frame.sensor_in_world, 1e-12));
  int nan = 0;
  for (int r = 0; r < rect.rows; ++r) {
    for (int c = 0; c < rect.cols; ++c) {
      const float a = decoded->range_m(r, c), b = expected.range_m(r, c);
      nan += std::isnan(b);
      EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << r << "," << c;
      EXPECT_EQ(decoded->edges(r, c), expected.edges(r, c));
    }
  }
  EXPECT_LT(nan, rect.rows * rect.cols);
}

TEST(SubimageConversion, InconsistentSubimagesAreRefusedNamingTheField) {
  v1::Subimage good;
  SubimageToProto(TestFrame(), core::PixelRect{0, 0, 4, 4}, &good);
  v1::Subimage bad = good;
  bad.mutable_range_m()->pop_back();
  EXPECT_THAT(SubimageFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("range_m")));
  bad = good;
  bad.set_col_offset(good.full_cols() - 2);
  EXPECT_THAT(SubimageFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("leaves the")));
  bad = good;
  bad.set_full_rows(1);
  EXPECT_THAT(SubimageFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("full_rows")));
  bad = good;
  bad.clear_sensor_in_world();
  EXPECT_THAT(SubimageFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("sensor_in_world")));
  bad = good;
  bad.mutable_edges()->clear();
  EXPECT_THAT(SubimageFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("edges")));
}

TEST(SubimageRequestConversion, NeedsAPolygonAndABand) {
  v1::SubimageRequest request;
  for (auto [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}) {
    v1::Point2* p = request.add_polygon_world();
    p->set_x_m(x);
    p->set_y_m(y);
  }
  EXPECT_THAT(SubimageRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("band: must be set")));
  request.mutable_band()->set_min_m(-1.0);
  request.mutable_band()->set_max_m(2.0);
  request.set_max_images(3);
  request.set_source_id("x");
  absl::StatusOr<ParsedSubimageRequest> parsed = SubimageRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  EXPECT_EQ(parsed->prism.polygon.vertices_m.size(), 3u);
  EXPECT_EQ(parsed->prism.band.max_m, 2.0);
  EXPECT_EQ(parsed->max_images, 3);
  EXPECT_EQ(parsed->source_id, "x");
  request.mutable_polygon_world()->RemoveLast();
  EXPECT_THAT(SubimageRequestFromProto(request),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("polygon_world")));
}

}  // namespace
}  // namespace locus::proto
