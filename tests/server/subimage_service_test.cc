// GetSubimages through the real server (in-memory store) and the real
// client: the frames that see a world-frame prism, newest first, each with
// exactly its rectangle's pixels; bad input named; GetStats counting the
// subimages and the bytes they saved; maps built in-process look only at
// the frames that see them and lose nothing by it.

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "server/locus_server.h"
#include "server/subimage_query.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ParseText;
using testing::PlaneFrameOptions;

// Frames 1..5 with the body at x = 0, 5, 10, 15, 20 over the plane z = 0,
// heading +x (each sees the ground from about 1.1 m to 9 m ahead); frame 1
// is the newest.
PlaneFrameOptions FrameAt(int id) {
  PlaneFrameOptions options;
  options.frame_id = id;
  options.acquired_ns = 1'000'000'000LL * (10 - id);
  options.body_position_m = Eigen::Vector3d(5.0 * (id - 1), 0.0, 1.0);
  return options;
}

// x in [11.5, 12.5], y in [-0.5, 0.5]: seen by frames 2 and 3 only.
constexpr char kRegion[] = R"pb(
  polygon_world { x_m: 11.5 y_m: -0.5 }
  polygon_world { x_m: 12.5 y_m: -0.5 }
  polygon_world { x_m: 12.5 y_m: 0.5 }
  polygon_world { x_m: 11.5 y_m: 0.5 }
  band { min_m: -0.3 max_m: 0.3 }
)pb";

constexpr char kRegionMap[] = R"pb(
  polygon { x_m: 11.5 y_m: -0.5 }
  polygon { x_m: 12.5 y_m: -0.5 }
  polygon { x_m: 12.5 y_m: 0.5 }
  polygon { x_m: 11.5 y_m: 0.5 }
  band { min_m: -0.3 max_m: 0.3 }
  resolution_m: 0.05
  reference_frame: REFERENCE_FRAME_WORLD
)pb";

class SubimageServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    client_ = std::make_unique<client::TerrainMapClient>(server_->InProcessChannel());
    auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    std::vector<v1::Frame> frames;
    for (int id = 1; id <= 5; ++id) frames.push_back(testing::MakePlaneFrameProto(FrameAt(id)));
    testing::StreamResult streamed = testing::StreamAll(*stub, frames);
    ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
    for (const v1::FrameAck& ack : streamed.acks) ASSERT_EQ(ack.status().code(), 0);
  }

  absl::StatusOr<std::vector<core::Subimage>> GetSubimages(const std::string& text) {
    return client_->GetSubimages(ParseText<v1::SubimageRequest>(text), absl::Seconds(60));
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<client::TerrainMapClient> client_;
};

bool SameFloats(const cv::Mat1f& a, const cv::Mat1f& b) {
  if (a.size() != b.size()) return false;
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) {
      const bool both_nan = std::isnan(a(r, c)) && std::isnan(b(r, c));
      if (!both_nan && a(r, c) != b(r, c)) return false;
    }
  }
  return true;
}

TEST_F(SubimageServiceTest, StreamsTheFramesThatSeeTheRegionNewestFirstWithTheirPixels) {
  absl::StatusOr<std::vector<core::Subimage>> subimages = GetSubimages(kRegion);
  ASSERT_THAT(subimages, IsOk());
  std::vector<uint64_t> ids;
  for (const core::Subimage& s : *subimages) ids.push_back(s.frame_id);
  ASSERT_THAT(ids, ElementsAre(2, 3));

  const auto request = ParseText<v1::SubimageRequest>(kRegion);
  const auto parsed = proto::SubimageRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  for (const core::Subimage& subimage : *subimages) {
    auto stored = server_->image_queue().Load({subimage.source_id, subimage.frame_id});
    ASSERT_THAT(stored, IsOk());
    const core::PreprocessedFrame& frame = **stored;
    EXPECT_EQ(subimage.acquired_ns, frame.frame.acquired_ns);
    EXPECT_EQ(subimage.rect,
              core::SubimageRect(frame.frame.scanner, frame.frame.sensor_in_world, parsed->prism));
    EXPECT_EQ(subimage.scanner.rows, frame.frame.scanner.rows);
    EXPECT_EQ(subimage.scanner.cols, frame.frame.scanner.cols);
    EXPECT_DOUBLE_EQ(subimage.scanner.azimuth_fov_rad, frame.frame.scanner.azimuth_fov_rad);
    EXPECT_TRUE(subimage.sensor_in_world.isApprox(frame.frame.sensor_in_world, 1e-9));
    EXPECT_DOUBLE_EQ(subimage.range_stddev_m, frame.frame.conversion.range_stddev_m);
    const cv::Rect roi(subimage.rect.col_offset, subimage.rect.row_offset, subimage.rect.cols,
                       subimage.rect.rows);
    EXPECT_TRUE(SameFloats(subimage.range_m, frame.range_m(roi)));
    EXPECT_EQ(cv::countNonZero(subimage.edges != frame.edges(roi)), 0);
    EXPECT_GT(cv::countNonZero(subimage.range_m == subimage.range_m), 0) << "valid ranges";
  }
}

TEST_F(SubimageServiceTest, NoFrameSeeingTheRegionIsOkWithNoSubimage) {
  absl::StatusOr<std::vector<core::Subimage>> none = GetSubimages(R"pb(
    polygon_world { x_m: 11.5 y_m: 30 }
    polygon_world { x_m: 12.5 y_m: 30 }
    polygon_world { x_m: 12.5 y_m: 31 }
    band { min_m: -0.3 max_m: 0.3 }
  )pb");
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->empty());
}

TEST_F(SubimageServiceTest, MaxImagesAndSourceIdLimitTheAnswer) {
  auto one = client_->GetSubimages(
      ParseText<v1::SubimageRequest>(std::string(kRegion) + "max_images: 1"), absl::Seconds(60));
  ASSERT_THAT(one, IsOk());
  ASSERT_EQ(one->size(), 1u);
  EXPECT_EQ(one->front().frame_id, 2u);
  auto other = client_->GetSubimages(
      ParseText<v1::SubimageRequest>(std::string(kRegion) + "source_id: 'other'"),
      absl::Seconds(60));
  ASSERT_THAT(other, IsOk());
  EXPECT_TRUE(other->empty());
}

TEST_F(SubimageServiceTest, BadPolygonOrBandIsInvalidArgumentNamingTheField) {
  EXPECT_THAT(GetSubimages(R"pb(
                polygon_world { x_m: 0 y_m: 0 }
                polygon_world { x_m: 1 y_m: 0 }
                band { min_m: -1 max_m: 1 }
              )pb"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("polygon_world")));
  EXPECT_THAT(GetSubimages(R"pb(
                polygon_world { x_m: nan y_m: 0 }
                polygon_world { x_m: 1 y_m: 0 }
                polygon_world { x_m: 1 y_m: 1 }
                band { min_m: -1 max_m: 1 }
              )pb"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("polygon_world[0]")));
  EXPECT_THAT(GetSubimages(R"pb(
                polygon_world { x_m: 0 y_m: 0 }
                polygon_world { x_m: 1 y_m: 0 }
                polygon_world { x_m: 1 y_m: 1 }
              )pb"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("band: must be set")));
  EXPECT_THAT(GetSubimages(R"pb(
                polygon_world { x_m: 0 y_m: 0 }
                polygon_world { x_m: 1 y_m: 0 }
                polygon_world { x_m: 1 y_m: 1 }
                band { min_m: 1 max_m: -1 }
              )pb"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("band: min_m and max_m")));
  // The server goes on answering.
  EXPECT_THAT(GetSubimages(kRegion), IsOk());
}

TEST_F(SubimageServiceTest, StatsCountSubimagesAndTheBytesTheySaved) {
  const v1::Stats before = client_->GetStats().value();
  EXPECT_EQ(before.subimages_transferred(), 0u);
  EXPECT_EQ(before.bytes_saved_by_subimaging(), 0u);

  absl::StatusOr<std::vector<core::Subimage>> subimages = GetSubimages(kRegion);
  ASSERT_THAT(subimages, IsOk());
  uint64_t saved = 0;
  for (const core::Subimage& s : *subimages) saved += BytesSavedBySubimage(s.scanner, s.rect);
  EXPECT_GT(saved, 0u);
  const v1::Stats after_query = client_->GetStats().value();
  EXPECT_EQ(after_query.subimages_transferred(), subimages->size());
  EXPECT_EQ(after_query.bytes_saved_by_subimaging(), saved);

  // A map over the same prism uses the same subimages in-process.
  auto map = client_->GetElevationMap(ParseText<v1::MapRequest>(kRegionMap), absl::Seconds(60));
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->map.stats.images_examined, 2);
  const v1::Stats after_map = client_->GetStats().value();
  EXPECT_EQ(after_map.subimages_transferred(), 2 * subimages->size());
  EXPECT_EQ(after_map.bytes_saved_by_subimaging(), 2 * saved);
  EXPECT_EQ(after_map.maps_built(), 1u);
  EXPECT_EQ(after_map.images_acquired(), 5u);
  EXPECT_GT(after_map.points_computed(), 0u);
}

// The map looks at 2 of the 5 frames and is the same map the solver makes
// from all 5: the frames left out could not see it.
TEST_F(SubimageServiceTest, MapsLookOnlyAtTheFramesThatSeeThemAndLoseNothing) {
  const auto request = ParseText<v1::MapRequest>(kRegionMap);
  auto served = client_->GetElevationMap(request, absl::Seconds(60));
  ASSERT_THAT(served, IsOk());
  EXPECT_EQ(served->map.stats.images_examined, 2);
  EXPECT_GT(served->map.stats.cells_known, 0);

  auto parsed = proto::MapRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  std::vector<core::PreprocessedFrame> frames;
  for (int id = 1; id <= 5; ++id) {
    auto frame =
        core::PreprocessFrame(testing::MakePlaneFrame(FrameAt(id)), server_->options().preprocess);
    ASSERT_THAT(frame, IsOk());
    frames.push_back(*std::move(frame));
  }
  // Newest first: frame 1 is the newest.
  std::vector<const core::PreprocessedFrame*> all;
  for (const core::PreprocessedFrame& f : frames) all.push_back(&f);
  auto direct = core::LocusSolver(server_->options().solver).Solve(parsed->spec, all);
  ASSERT_THAT(direct, IsOk());
  EXPECT_EQ(direct->stats.images_examined, 5);
  EXPECT_EQ(served->map.label, direct->label);
  ASSERT_EQ(served->map.elevation_m.size(), direct->elevation_m.size());
  for (std::size_t i = 0; i < direct->elevation_m.size(); ++i) {
    const float a = served->map.elevation_m[i], b = direct->elevation_m[i];
    EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << "cell " << i;
  }
}

}  // namespace
}  // namespace locus::server
