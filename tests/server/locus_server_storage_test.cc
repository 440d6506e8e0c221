// The storage options of a whole server: retention reaches the RocksDB
// store, the cache budget reaches the Image Queue Manager, and a restarted
// server serves the retained frames' map unchanged.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/scanner_model.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/frame_cache.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using ::testing::StartsWith;

v1::MapRequest WorldMapRequest() {
  v1::MapRequest request;
  for (auto [x, y] : {std::pair{2.0, -0.5}, {3.0, -0.5}, {3.0, 0.5}, {2.0, 0.5}}) {
    v1::Point2* vertex = request.add_polygon();
    vertex->set_x_m(x);
    vertex->set_y_m(y);
  }
  request.set_resolution_m(0.1);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  return request;
}

std::string MapBytes(LocusServer& server) {
  auto stub = v1::TerrainMapService::NewStub(server.InProcessChannel());
  grpc::ClientContext context;
  v1::ElevationMap map;
  const grpc::Status status = stub->GetElevationMap(&context, WorldMapRequest(), &map);
  EXPECT_TRUE(status.ok()) << status.error_message();
  map.mutable_stats()->clear_compute_ms();
  return map.SerializeAsString();
}

TEST(LocusServerStorageTest, RetentionAndCacheBudgetsApplyAndSurviveARestart) {
  locus::testing::TempDir dir;
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "rocksdb:" + dir.path() + "/store";
  options.map_workers = 2;
  // One, so that the stream's frames are stored in order. Two workers may
  // store frame n+1 before frame n, which then joins the bucket before it:
  // that bucket holds two frames, and retention, which reclaims whole
  // buckets, keeps 6 (3 runs in 150 failed the bounds below so).
  options.ingest_workers = 1;
  options.retention.max_frames = 4;
  // Room for one decoded 64 x 64 test frame, not two.
  core::ScannerModel scanner;
  scanner.rows = scanner.cols = 64;
  options.cache_bytes = DecodedFrameBytes(scanner) * 3 / 2;
  std::string map_before;
  {
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    std::vector<v1::Frame> frames;
    for (uint64_t id = 1; id <= 12; ++id) {
      frames.push_back(testing::MakePlaneFrameProto(
          {.frame_id = id, .acquired_ns = static_cast<int64_t>(id) * 1'000'000'000}));
    }
    auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
    const testing::StreamResult result = testing::StreamAll(*stub, frames);
    ASSERT_EQ(result.acks.size(), 12u);
    for (const v1::FrameAck& ack : result.acks) EXPECT_EQ(ack.status().code(), 0);

    ImageQueue& queue = (*server)->image_queue();
    // The newest 4 at least; older ones only within the bucket being closed.
    EXPECT_GE(queue.size(), 4u);
    EXPECT_LE(queue.size(), 5u);
    EXPECT_EQ(queue.Infos().front().key.frame_id, 12u);
    EXPECT_GE(queue.Infos().back().key.frame_id, 8u);
    EXPECT_LE(queue.cache_usage().frames, 1u);
    EXPECT_LE(queue.cache_usage().bytes, options.cache_bytes);
    map_before = MapBytes(**server);  // frames not cached are read back
    EXPECT_LE(queue.cache_usage().bytes, options.cache_bytes);
  }
  absl::StatusOr<std::unique_ptr<LocusServer>> restarted = LocusServer::Start(options);
  ASSERT_THAT(restarted, IsOk());
  EXPECT_GE((*restarted)->image_queue().size(), 4u);
  EXPECT_LE((*restarted)->image_queue().size(), 5u);
  EXPECT_EQ(MapBytes(**restarted), map_before);
}

v1::FrameAck SendOne(LocusServer& server, const v1::Frame& frame) {
  auto stub = v1::TerrainMapService::NewStub(server.InProcessChannel());
  const testing::StreamResult result = testing::StreamAll(*stub, {frame});
  EXPECT_EQ(result.acks.size(), 1u);
  return result.acks.empty() ? v1::FrameAck() : result.acks.front();
}

TEST(LocusServerStorageTest, AFrameFromTheFutureIsRefusedAndReclaimsNothing) {
  locus::testing::TempDir dir;
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "rocksdb:" + dir.path() + "/store";
  options.map_workers = 2;
  options.retention.max_age_ns = int64_t{3600} * 1'000'000'000;
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  ASSERT_THAT(server, IsOk());
  ImageQueue& queue = (*server)->image_queue();
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  constexpr int64_t kSecondNs = 1'000'000'000;
  std::vector<v1::Frame> frames;
  for (uint64_t id = 1; id <= 30; ++id) {
    frames.push_back(testing::MakePlaneFrameProto(
        {.frame_id = id, .acquired_ns = now_ns - static_cast<int64_t>(31 - id) * kSecondNs}));
  }
  auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
  for (const v1::FrameAck& ack : testing::StreamAll(*stub, frames).acks) {
    ASSERT_EQ(ack.status().code(), 0) << ack.status().message();
  }
  ASSERT_EQ(queue.size(), 30u);

  // A bridge clock glitch: ten years ahead, or the largest time there is.
  const int64_t ten_years_ns = int64_t{10} * 365 * 24 * 3600 * kSecondNs;
  uint64_t id = 100;
  for (const int64_t future_ns : {now_ns + ten_years_ns, std::numeric_limits<int64_t>::max()}) {
    const v1::FrameAck ack = SendOne(
        **server, testing::MakePlaneFrameProto({.frame_id = ++id, .acquired_ns = future_ns}));
    EXPECT_EQ(ack.status().code(), grpc::StatusCode::INVALID_ARGUMENT) << future_ns;
    EXPECT_THAT(ack.status().message(), StartsWith("acquired_ns: "));
    EXPECT_THAT(ack.status().message(), HasSubstr("ahead of the server's clock"));
    EXPECT_EQ(queue.size(), 30u);
  }

  // Real frames go on being stored: one now, one a little ahead (within the
  // tolerance).
  const int64_t tolerance_ns = options.max_clock_ahead_s * kSecondNs;
  for (const int64_t acquired_ns : {now_ns, now_ns + tolerance_ns / 2}) {
    const v1::FrameAck ack = SendOne(
        **server, testing::MakePlaneFrameProto({.frame_id = ++id, .acquired_ns = acquired_ns}));
    EXPECT_EQ(ack.status().code(), 0) << ack.status().message();
    EXPECT_FALSE(ack.duplicate());
    EXPECT_EQ(queue.Infos().front().key.frame_id, id);
  }
  EXPECT_EQ(queue.size(), 32u);
}

}  // namespace
}  // namespace locus::server
