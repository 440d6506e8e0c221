// GetStats: besides Table 1, the server's version and uptime, the frame
// cache and the work queues, as the service sees them.

#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "program/version.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"

namespace locus::server {
namespace {

using ::testing::StartsWith;

class ServerStats : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.map_workers = 2;
    options.map_queue_capacity = 3;
    options.cache_bytes = 8 << 20;
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    stub_ = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  }

  v1::Stats Stats() {
    grpc::ClientContext context;
    v1::Stats stats;
    EXPECT_TRUE(stub_->GetStats(&context, v1::StatsRequest(), &stats).ok());
    return stats;
  }

  grpc::Status Map() {
    grpc::ClientContext context;
    v1::ElevationMap map;
    return stub_->GetElevationMap(
        &context, testing::ParseText<v1::MapRequest>(testing::kFrontSquareMapRequest), &map);
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

TEST_F(ServerStats, ReportVersionUptimeAndTheCacheAMapUsed) {
  testing::StreamPlaneWalk(*stub_, 2);
  ASSERT_TRUE(Map().ok());
  const v1::Stats stats = Stats();
  EXPECT_THAT(stats.server_version(), StartsWith(std::string(program::LocusVersion()) + " (git "));
  EXPECT_GT(stats.uptime_s(), 0.0);
  EXPECT_LT(stats.uptime_s(), 600.0);
  EXPECT_EQ(stats.frames_held(), 2u);
  EXPECT_EQ(stats.cache_frames(), 2u);
  EXPECT_GT(stats.cache_bytes(), 0u);
  EXPECT_EQ(stats.cache_budget_bytes(), 8u << 20);
  // The map read both frames, both cached since they were stored.
  EXPECT_GE(stats.cache_hits(), 2u);
  EXPECT_EQ(stats.cache_misses(), 0u);
  EXPECT_EQ(stats.map_queue_capacity(), 3u);
  EXPECT_EQ(stats.ingest_queue_capacity(), 64u);
  EXPECT_EQ(stats.maps_shed(), 0u);
  EXPECT_EQ(stats.frames_shed(), 0u);
  const v1::Stats later = Stats();
  EXPECT_GE(later.uptime_s(), stats.uptime_s());
}

TEST_F(ServerStats, ReportTheQueuesAndTheMapsShedWhenTheQueueIsFull) {
  // Both map threads held, the queue filled: the next map is shed.
  absl::Notification release;
  const auto hold = [&release] { release.WaitForNotification(); };
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(server_->map_pool().TrySubmit(hold));
  while (server_->map_pool().running() < 2) absl::SleepFor(absl::Milliseconds(5));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(server_->map_pool().TrySubmit(hold));
  EXPECT_EQ(Map().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const v1::Stats stats = Stats();
  EXPECT_EQ(stats.maps_running(), 2u);
  EXPECT_EQ(stats.map_queue_depth(), 3u);
  EXPECT_EQ(stats.maps_shed(), 1u);
  EXPECT_EQ(stats.ingest_queue_depth(), 0u);
  release.Notify();
  server_.reset();  // runs the queued tasks while `release` lives
}

}  // namespace
}  // namespace locus::server
