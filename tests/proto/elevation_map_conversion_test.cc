#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/elevation_map.h"
#include "core/field_error.h"
#include "core/pose.h"
#include "gmock/gmock.h"
#include "google/rpc/error_details.pb.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/support/status_matchers.h"

namespace locus::proto {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::StartsWith;

core::ElevationMap MakeMap() {
  core::GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(-1.5, 2.25);
  grid.resolution_m = 0.05;
  grid.rows = 7;
  grid.cols = 11;
  core::ElevationMap map = core::ElevationMap::AllUnknown(
      grid, core::PoseFromTranslationRpy({4.0, 5.0, 0.2}, 0.0, 0.1, 1.2));
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> height(-0.5f, 0.5f);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    switch (i % 3) {
      case 0:
        break;  // UNKNOWN, NaN everywhere
      case 1:
        map.label[i] = static_cast<uint8_t>(core::CellLabel::kOccluded);
        map.upper_bound_m[i] = height(rng);
        break;
      case 2:
        map.label[i] = static_cast<uint8_t>(core::CellLabel::kKnown);
        map.elevation_m[i] = height(rng);
        map.stddev_m[i] = 0.01f + std::abs(height(rng));
        break;
    }
  }
  map.CountLabels();
  map.stats.images_examined = 4;
  map.stats.images_skipped = 9;
  map.stats.subimages_used = 2;
  map.stats.compute_ms = 12.5;
  return map;
}

// Equal bit patterns, so NaN == NaN.
bool SameFloats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(ElevationMapConversionTest, RoundTripPreservesEveryField) {
  const core::ElevationMap map = MakeMap();
  v1::ElevationMap wire;
  ElevationMapToProto(map, v1::REFERENCE_FRAME_CUSTOM, &wire);
  EXPECT_EQ(wire.reference_frame(), v1::REFERENCE_FRAME_CUSTOM);
  EXPECT_EQ(wire.rows(), 7u);
  EXPECT_EQ(wire.cols(), 11u);
  EXPECT_EQ(wire.elevation_m().size(), 4u * 77);
  EXPECT_EQ(wire.label().size(), 77u);

  const absl::StatusOr<core::ElevationMap> decoded = ElevationMapFromProto(wire);
  ASSERT_THAT(decoded, IsOk());
  EXPECT_EQ(decoded->grid.origin_m, map.grid.origin_m);
  EXPECT_EQ(decoded->grid.resolution_m, map.grid.resolution_m);
  EXPECT_EQ(decoded->grid.rows, map.grid.rows);
  EXPECT_EQ(decoded->grid.cols, map.grid.cols);
  EXPECT_TRUE(decoded->map_in_world.matrix().isApprox(map.map_in_world.matrix(), 1e-12));
  EXPECT_TRUE(SameFloats(decoded->elevation_m, map.elevation_m));
  EXPECT_TRUE(SameFloats(decoded->upper_bound_m, map.upper_bound_m));
  EXPECT_TRUE(SameFloats(decoded->stddev_m, map.stddev_m));
  EXPECT_EQ(decoded->label, map.label);
  EXPECT_EQ(decoded->stats.images_examined, 4);
  EXPECT_EQ(decoded->stats.images_skipped, 9);
  EXPECT_EQ(decoded->stats.subimages_used, 2);
  EXPECT_EQ(decoded->stats.cells_unknown, map.stats.cells_unknown);
  EXPECT_EQ(decoded->stats.cells_occluded, map.stats.cells_occluded);
  EXPECT_EQ(decoded->stats.cells_known, map.stats.cells_known);
  EXPECT_EQ(decoded->stats.compute_ms, 12.5);
}

TEST(ElevationMapConversionTest, LayersAreLittleEndianFloat32) {
  core::ElevationMap map = MakeMap();
  map.elevation_m[0] = 1.0f;  // 0x3F800000
  v1::ElevationMap wire;
  ElevationMapToProto(map, v1::REFERENCE_FRAME_WORLD, &wire);
  EXPECT_EQ(static_cast<uint8_t>(wire.elevation_m()[0]), 0x00);
  EXPECT_EQ(static_cast<uint8_t>(wire.elevation_m()[2]), 0x80);
  EXPECT_EQ(static_cast<uint8_t>(wire.elevation_m()[3]), 0x3F);
}

TEST(ElevationMapConversionTest, WrongLayerLengthIsInvalidArgumentNamingField) {
  v1::ElevationMap wire;
  ElevationMapToProto(MakeMap(), v1::REFERENCE_FRAME_WORLD, &wire);
  {
    v1::ElevationMap bad = wire;
    bad.mutable_elevation_m()->pop_back();
    EXPECT_THAT(ElevationMapFromProto(bad),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         "elevation_m: expected 308 bytes (4 x 7 x 11), got 307"));
  }
  {
    v1::ElevationMap bad = wire;
    bad.clear_upper_bound_m();
    EXPECT_THAT(ElevationMapFromProto(bad),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("upper_bound_m:")));
  }
  {
    v1::ElevationMap bad = wire;
    bad.mutable_stddev_m()->append("xxxx");
    EXPECT_THAT(ElevationMapFromProto(bad),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("stddev_m:")));
  }
  {
    v1::ElevationMap bad = wire;
    bad.mutable_label()->push_back('\0');
    EXPECT_THAT(ElevationMapFromProto(bad),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         "label: expected 77 bytes (1 x 7 x 11), got 78"));
  }
}

TEST(ElevationMapConversionTest, UnknownLabelValueIsInvalidArgument) {
  v1::ElevationMap wire;
  ElevationMapToProto(MakeMap(), v1::REFERENCE_FRAME_WORLD, &wire);
  (*wire.mutable_label())[5] = 3;
  EXPECT_THAT(ElevationMapFromProto(wire),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("label:")));
}

TEST(ElevationMapConversionTest, BadGeometryIsInvalidArgumentNamingField) {
  v1::ElevationMap wire;
  ElevationMapToProto(MakeMap(), v1::REFERENCE_FRAME_WORLD, &wire);
  v1::ElevationMap bad = wire;
  bad.set_resolution_m(0.0);
  EXPECT_THAT(ElevationMapFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("resolution_m:")));
  bad = wire;
  bad.clear_map_in_world();
  EXPECT_THAT(ElevationMapFromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("map_in_world:")));
}

TEST(ElevationMapConversionTest, EmptyMapRoundTrips) {
  core::GridGeometry grid;
  grid.resolution_m = 0.1;
  const core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  v1::ElevationMap wire;
  ElevationMapToProto(map, v1::REFERENCE_FRAME_WORLD, &wire);
  const absl::StatusOr<core::ElevationMap> decoded = ElevationMapFromProto(wire);
  ASSERT_THAT(decoded, IsOk());
  EXPECT_EQ(decoded->grid.size(), 0u);
}

TEST(StatusConversionTest, RoundTripPreservesCodeAndMessage) {
  const absl::Status status = absl::InvalidArgumentError("resolution_m: must be > 0");
  v1::Status wire;
  StatusToProto(status, &wire);
  EXPECT_EQ(wire.code(), 3);
  EXPECT_EQ(wire.message(), "resolution_m: must be > 0");
  EXPECT_EQ(StatusFromProto(wire), status);

  StatusToProto(absl::OkStatus(), &wire);
  EXPECT_EQ(wire.code(), 0);
  EXPECT_THAT(StatusFromProto(wire), IsOk());

  wire.set_code(14);
  wire.set_message("try later");
  EXPECT_EQ(StatusFromProto(wire), absl::UnavailableError("try later"));
}

TEST(StatusConversionTest, RefusedFieldRoundTripsAsBadRequestDetails) {
  const absl::Status status = core::FieldError("acquired_ns", "must be > 0, got -1");
  v1::Status wire;
  StatusToProto(status, &wire);
  ASSERT_EQ(wire.details_size(), 1);
  google::rpc::BadRequest bad_request;
  ASSERT_TRUE(wire.details(0).UnpackTo(&bad_request));
  ASSERT_EQ(bad_request.field_violations_size(), 1);
  EXPECT_EQ(bad_request.field_violations(0).field(), "acquired_ns");
  EXPECT_EQ(bad_request.field_violations(0).description(), "must be > 0, got -1");
  const absl::Status decoded = StatusFromProto(wire);
  EXPECT_EQ(decoded.message(), "acquired_ns: must be > 0, got -1");
  EXPECT_EQ(core::ViolatedField(decoded), "acquired_ns");
  // locus.v1.Status and google.rpc.Status share their wire format.
  google::rpc::Status rpc;
  ASSERT_TRUE(rpc.ParseFromString(wire.SerializeAsString()));
  EXPECT_EQ(core::ViolatedField(StatusFromRpcStatus(rpc)), "acquired_ns");
}

TEST(StatusConversionTest, OutOfRangeCodeIsUnknown) {
  v1::Status wire;
  wire.set_code(99);
  wire.set_message("odd");
  EXPECT_THAT(StatusFromProto(wire), StatusIs(absl::StatusCode::kUnknown));
}

}  // namespace
}  // namespace locus::proto
