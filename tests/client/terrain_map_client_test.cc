// TerrainMapClient and FrameUploader against a scripted in-process service.

#include "client/terrain_map_client.h"

#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "core/elevation_map.h"
#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::FakeServer;
using ::locus::testing::FakeTerrainMapService;
using ::locus::testing::IsOk;
using ::locus::testing::SmallFrame;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

core::ElevationMap SmallMap() {
  core::GridGeometry grid;
  grid.origin_m = Eigen::Vector2d(1.0, -2.0);
  grid.resolution_m = 0.25;
  grid.rows = 2;
  grid.cols = 3;
  core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  map.label[1] = static_cast<uint8_t>(core::CellLabel::kKnown);
  map.elevation_m[1] = 0.5f;
  map.stddev_m[1] = 0.02f;
  map.label[4] = static_cast<uint8_t>(core::CellLabel::kOccluded);
  map.upper_bound_m[4] = 1.5f;
  map.CountLabels();
  map.stats.images_examined = 3;
  map.stats.compute_ms = 4.5;
  return map;
}

class ClientTest : public ::testing::Test {
 protected:
  FakeServer server_;
  FakeTerrainMapService& service() { return server_.service(); }
};

TEST_F(ClientTest, ConnectRefusesAnEmptyAddress) {
  EXPECT_THAT(TerrainMapClient::Connect(""),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("address")));
}

TEST_F(ClientTest, KeepaliveIsOnByDefaultAndNeverFasterThanTheServerAllows) {
  const ClientOptions defaults;
  EXPECT_LT(defaults.keepalive_time, absl::InfiniteDuration());
  EXPECT_GE(defaults.keepalive_time, kMinKeepaliveTime);
  EXPECT_THAT(TerrainMapClient::Connect("127.0.0.1:1"), IsOk());

  ClientOptions too_fast;
  too_fast.keepalive_time = absl::Seconds(2);
  EXPECT_THAT(TerrainMapClient::Connect("127.0.0.1:1", too_fast),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("keepalive_time")));
  ClientOptions no_timeout;
  no_timeout.keepalive_timeout = absl::ZeroDuration();
  EXPECT_THAT(TerrainMapClient::Connect("127.0.0.1:1", no_timeout),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("keepalive_timeout")));
  ClientOptions off;
  off.keepalive_time = absl::InfiniteDuration();
  EXPECT_THAT(TerrainMapClient::Connect("127.0.0.1:1", off), IsOk());
}

TEST_F(ClientTest, ConnectDoesNotWaitAndWaitForReadyTimesOutOnNoServer) {
  // Port 1 on loopback: nothing listens there.
  auto client = TerrainMapClient::Connect("127.0.0.1:1");
  ASSERT_THAT(client, IsOk());
  EXPECT_EQ((*client)->target(), "127.0.0.1:1");
  const absl::Time start = absl::Now();
  EXPECT_THAT((*client)->WaitForReady(absl::Milliseconds(300)),
              StatusIs(absl::StatusCode::kDeadlineExceeded, HasSubstr("127.0.0.1:1")));
  EXPECT_LT(absl::Now() - start, absl::Seconds(5));
  EXPECT_THAT((*client)->GetStats(absl::Seconds(5)), StatusIs(absl::StatusCode::kUnavailable));
}

TEST_F(ClientTest, GetElevationMapDecodesTheReply) {
  v1::ElevationMap wire;
  proto::ElevationMapToProto(SmallMap(), v1::REFERENCE_FRAME_BODY_CURRENT, &wire);
  service().SetMapReply(wire);
  TerrainMapClient client(server_.channel());
  ASSERT_THAT(client.WaitForReady(absl::Seconds(5)), IsOk());

  v1::MapRequest request;
  request.set_resolution_m(0.25);
  request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  auto reply = client.GetElevationMap(request, absl::Seconds(5));
  ASSERT_THAT(reply, IsOk());
  EXPECT_EQ(reply->reference_frame, v1::REFERENCE_FRAME_BODY_CURRENT);
  EXPECT_EQ(reply->map.grid.rows, 2);
  EXPECT_EQ(reply->map.grid.cols, 3);
  EXPECT_DOUBLE_EQ(reply->map.grid.resolution_m, 0.25);
  EXPECT_DOUBLE_EQ(reply->map.grid.origin_m.x(), 1.0);
  EXPECT_EQ(reply->map.LabelAt(1), core::CellLabel::kKnown);
  EXPECT_FLOAT_EQ(reply->map.elevation_m[1], 0.5f);
  EXPECT_FLOAT_EQ(reply->map.upper_bound_m[4], 1.5f);
  EXPECT_EQ(reply->map.stats.cells_known, 1);
  EXPECT_EQ(reply->map.stats.cells_occluded, 1);
  EXPECT_EQ(reply->map.stats.images_examined, 3);
  EXPECT_DOUBLE_EQ(reply->map.stats.compute_ms, 4.5);
  EXPECT_DOUBLE_EQ(service().last_map_request().resolution_m(), 0.25);
}

TEST_F(ClientTest, GetElevationMapReturnsTheServersStatus) {
  service().SetMapError(
      grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "polygon: 2 vertices, need at least 3"));
  TerrainMapClient client(server_.channel());
  EXPECT_THAT(client.GetElevationMap(v1::MapRequest(), absl::Seconds(5)),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("GetElevationMap: polygon: 2 vertices")));
}

TEST_F(ClientTest, AConnectedClientRidesOutATransientUnavailableOnAMap) {
  v1::ElevationMap wire;
  proto::ElevationMapToProto(SmallMap(), v1::REFERENCE_FRAME_WORLD, &wire);
  service().SetMapReply(wire);
  service().FailNextMaps(2, grpc::Status(grpc::StatusCode::UNAVAILABLE, "restarting"));
  auto client = TerrainMapClient::Connect(server_.address());
  ASSERT_THAT(client, IsOk());
  auto reply = (*client)->GetElevationMap(v1::MapRequest(), absl::Seconds(10));
  ASSERT_THAT(reply, IsOk());
  EXPECT_EQ(reply->map.stats.cells_known, 1);
  EXPECT_EQ(service().map_calls(), 3);  // two refused, then answered
}

TEST_F(ClientTest, OnlyUnavailableIsRetriedAndRetryingCanBeTurnedOff) {
  service().FailNextMaps(1, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "polygon: 2"));
  auto client = TerrainMapClient::Connect(server_.address());
  ASSERT_THAT(client, IsOk());
  EXPECT_THAT((*client)->GetElevationMap(v1::MapRequest(), absl::Seconds(10)),
              StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_EQ(service().map_calls(), 1);

  ClientOptions no_retries;
  no_retries.retry_reads = false;
  auto plain = TerrainMapClient::Connect(server_.address(), no_retries);
  ASSERT_THAT(plain, IsOk());
  service().FailNextMaps(1, grpc::Status(grpc::StatusCode::UNAVAILABLE, "restarting"));
  EXPECT_THAT((*plain)->GetElevationMap(v1::MapRequest(), absl::Seconds(10)),
              StatusIs(absl::StatusCode::kUnavailable));
  EXPECT_EQ(service().map_calls(), 2);
}

TEST_F(ClientTest, WaitForReadyCallsWaitForAServerThatIsNotUpYet) {
  ClientOptions options;
  options.wait_for_ready = true;
  auto client = TerrainMapClient::Connect("127.0.0.1:1", options);
  ASSERT_THAT(client, IsOk());
  // Nothing listens: without wait-for-ready this is UNAVAILABLE at once.
  EXPECT_THAT((*client)->GetStats(absl::Milliseconds(600)),
              StatusIs(absl::StatusCode::kDeadlineExceeded));
  ClientOptions at_once;
  auto impatient = TerrainMapClient::Connect("127.0.0.1:1", at_once);
  ASSERT_THAT(impatient, IsOk());
  EXPECT_THAT((*impatient)->GetStats(absl::Seconds(5)), StatusIs(absl::StatusCode::kUnavailable));
}

TEST_F(ClientTest, GetElevationMapReportsAnUndecodableReplyAsInternal) {
  v1::ElevationMap wire;
  proto::ElevationMapToProto(SmallMap(), v1::REFERENCE_FRAME_WORLD, &wire);
  wire.mutable_label()->pop_back();  // 5 labels for 6 cells
  service().SetMapReply(wire);
  TerrainMapClient client(server_.channel());
  EXPECT_THAT(client.GetElevationMap(v1::MapRequest(), absl::Seconds(5)),
              StatusIs(absl::StatusCode::kInternal, HasSubstr("label")));
}

TEST_F(ClientTest, GetStats) {
  TerrainMapClient client(server_.channel());
  auto stats = client.GetStats();
  ASSERT_THAT(stats, IsOk());
  EXPECT_EQ(stats->frames_stored(), 0u);
}

TEST_F(ClientTest, UploaderDeliversFramesAndReportsDuplicates) {
  TerrainMapClient client(server_.channel());
  auto uploader = FrameUploader::Open(client);
  ASSERT_THAT(uploader, IsOk());
  auto first = (*uploader)->SendAndWait(SmallFrame(1));
  ASSERT_THAT(first, IsOk());
  EXPECT_EQ(first->source_id(), "test");
  EXPECT_EQ(first->frame_id(), 1u);
  EXPECT_FALSE(first->duplicate());
  auto second = (*uploader)->SendAndWait(SmallFrame(2));
  ASSERT_THAT(second, IsOk());
  auto again = (*uploader)->SendAndWait(SmallFrame(1));
  ASSERT_THAT(again, IsOk());
  EXPECT_TRUE(again->duplicate());
  EXPECT_TRUE((*uploader)->is_open());
  EXPECT_THAT((*uploader)->Close(), IsOk());
  EXPECT_FALSE((*uploader)->is_open());
  EXPECT_EQ(service().stored().size(), 2u);
  EXPECT_EQ(service().streams(), 1);
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(3)),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("closed")));
}

TEST_F(ClientTest, RefusedFrameIsAnErrorForThatFrameAndTheStreamGoesOn) {
  service().SetScript(2, FakeTerrainMapService::Script::kRefuse);
  auto uploader = FrameUploader::Open(server_.channel());
  ASSERT_THAT(uploader, IsOk());
  ASSERT_THAT((*uploader)->SendAndWait(SmallFrame(1)), IsOk());
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(2)),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("range_counts")));
  EXPECT_TRUE((*uploader)->is_open());
  ASSERT_THAT((*uploader)->SendAndWait(SmallFrame(3)), IsOk());
  EXPECT_THAT((*uploader)->Close(), IsOk());
  EXPECT_EQ(service().streams(), 1);
  EXPECT_EQ(service().stored().count({"test", 2}), 0u);
  EXPECT_THAT(service().received(), ElementsAre(1, 2, 3));
}

TEST_F(ClientTest, BrokenStreamClosesTheUploaderWithTheRpcStatus) {
  service().SetScript(2, FakeTerrainMapService::Script::kDropStreamOnce);
  auto uploader = FrameUploader::Open(server_.channel());
  ASSERT_THAT(uploader, IsOk());
  ASSERT_THAT((*uploader)->SendAndWait(SmallFrame(1)), IsOk());
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(2)),
              StatusIs(absl::StatusCode::kUnavailable,
                       ::testing::AllOf(HasSubstr("test/2"), HasSubstr("store restarting"))));
  EXPECT_FALSE((*uploader)->is_open());
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(3)),
              StatusIs(absl::StatusCode::kFailedPrecondition));
  EXPECT_THAT((*uploader)->Close(), StatusIs(absl::StatusCode::kUnavailable));

  // A new uploader re-sends the unacked frame: it had been stored.
  auto retry = FrameUploader::Open(server_.channel());
  ASSERT_THAT(retry, IsOk());
  auto ack = (*retry)->SendAndWait(SmallFrame(2));
  ASSERT_THAT(ack, IsOk());
  EXPECT_TRUE(ack->duplicate());
}

TEST_F(ClientTest, AckForAnotherFrameIsInternalAndClosesTheUploader) {
  service().SetScript(1, FakeTerrainMapService::Script::kWrongKeyOnce);
  auto uploader = FrameUploader::Open(server_.channel());
  ASSERT_THAT(uploader, IsOk());
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(1)),
              StatusIs(absl::StatusCode::kInternal, HasSubstr("test/1001")));
  EXPECT_FALSE((*uploader)->is_open());
}

TEST_F(ClientTest, MissingAckTimesOutAndClosesTheUploader) {
  service().SetScript(1, FakeTerrainMapService::Script::kStallOnce);
  UploaderOptions options;
  options.ack_timeout = absl::Milliseconds(300);
  auto uploader = FrameUploader::Open(server_.channel(), options);
  ASSERT_THAT(uploader, IsOk());
  const absl::Time start = absl::Now();
  EXPECT_THAT((*uploader)->SendAndWait(SmallFrame(1)),
              StatusIs(absl::StatusCode::kDeadlineExceeded, HasSubstr("test/1")));
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(250));
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
  EXPECT_FALSE((*uploader)->is_open());
}

TEST_F(ClientTest, UploaderToNoServerFailsWithinTheAckTimeout) {
  auto client = TerrainMapClient::Connect("127.0.0.1:1");
  ASSERT_THAT(client, IsOk());
  UploaderOptions options;
  options.ack_timeout = absl::Milliseconds(500);
  auto uploader = FrameUploader::Open(**client, options);  // never blocks
  ASSERT_THAT(uploader, IsOk());
  const absl::Time start = absl::Now();
  const auto ack = (*uploader)->SendAndWait(SmallFrame(1));
  EXPECT_FALSE(ack.ok());
  EXPECT_TRUE(ack.status().code() == absl::StatusCode::kDeadlineExceeded ||
              ack.status().code() == absl::StatusCode::kUnavailable)
      << ack.status();
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
  EXPECT_FALSE((*uploader)->is_open());
}

TEST_F(ClientTest, DestroyingAnOpenUploaderCancelsTheStream) {
  auto uploader = FrameUploader::Open(server_.channel());
  ASSERT_THAT(uploader, IsOk());
  ASSERT_THAT((*uploader)->SendAndWait(SmallFrame(1)), IsOk());
  uploader->reset();  // must not hang
  SUCCEED();
}

TEST_F(ClientTest, OpenRefusesBadArguments) {
  EXPECT_THAT(FrameUploader::Open(std::shared_ptr<grpc::Channel>()),
              StatusIs(absl::StatusCode::kInvalidArgument));
  UploaderOptions options;
  options.ack_timeout = absl::ZeroDuration();
  EXPECT_THAT(FrameUploader::Open(server_.channel(), options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("ack_timeout")));
}

}  // namespace
}  // namespace locus::client
