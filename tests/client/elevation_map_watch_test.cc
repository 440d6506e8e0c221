// TerrainMapClient::WatchElevationMap against the real server in-process
// (in-memory store): maps as core types, bounded waits, errors, and how a
// watch ends from either side.

#include "client/elevation_map_watch.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::SizeIs;

constexpr absl::Duration kMustHappen = absl::Seconds(20);

v1::MapRequest WorldSquare() {
  v1::MapRequest request;
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{2.0, -0.5}, {3.0, -0.5}, {3.0, 0.5}, {2.0, 0.5}}) {
    v1::Point2* point = request.add_polygon();
    point->set_x_m(x);
    point->set_y_m(y);
  }
  request.set_resolution_m(0.1);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  return request;
}

double MeanKnownElevation(const core::ElevationMap& map) {
  double sum = 0.0;
  int known = 0;
  for (std::size_t i = 0; i < map.label.size(); ++i) {
    if (map.LabelAt(i) != core::CellLabel::kKnown) continue;
    sum += map.elevation_m[i];
    ++known;
  }
  return known > 0 ? sum / known : std::nan("");
}

class ElevationMapWatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.watch_min_interval_ms = 0;
    server_ = server::LocusServer::Start(options).value();
    client_ = std::make_unique<TerrainMapClient>(server_->InProcessChannel());
  }

  // Stores flat ground at `ground_z_m` seen from a body at the origin.
  void StoreFrame(uint64_t id, double ground_z_m) {
    server::testing::PlaneFrameOptions options;
    options.frame_id = id;
    options.acquired_ns = 1'000'000'000LL * static_cast<int64_t>(id);
    options.ground_z_m = ground_z_m;
    options.body_position_m.z() = ground_z_m + 1.0;
    server::testing::StreamResult result = server::testing::StreamAll(
        client_->stub(), {server::testing::MakePlaneFrameProto(options)});
    ASSERT_TRUE(result.status.ok()) << result.status.error_message();
    ASSERT_THAT(result.acks, SizeIs(1));
    ASSERT_EQ(result.acks[0].status().code(), 0) << result.acks[0].status().message();
  }

  std::unique_ptr<server::LocusServer> server_;
  std::unique_ptr<TerrainMapClient> client_;
};

TEST_F(ElevationMapWatchTest, EachFrameThatSeesTheRegionBringsAFreshMap) {
  StoreFrame(1, 0.0);
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
  ASSERT_THAT(watch->WaitUntilSubscribed(kMustHappen), IsOk());

  absl::StatusOr<ElevationMapReply> first = watch->Next(kMustHappen);
  ASSERT_THAT(first, IsOk());
  EXPECT_EQ(first->reference_frame, v1::REFERENCE_FRAME_WORLD);
  EXPECT_EQ(first->map.grid.rows, 10);
  EXPECT_EQ(first->map.stats.cells_known, 100);
  EXPECT_NEAR(MeanKnownElevation(first->map), 0.0, 0.02);

  StoreFrame(2, 0.25);
  absl::StatusOr<ElevationMapReply> second = watch->Next(kMustHappen);
  ASSERT_THAT(second, IsOk());
  EXPECT_EQ(second->map.stats.images_examined, 2);
  EXPECT_NEAR(MeanKnownElevation(second->map), 0.25, 0.02);
}

TEST_F(ElevationMapWatchTest, NextGivesDeadlineExceededWhenNoMapComesAndTheWatchGoesOn) {
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
  ASSERT_THAT(watch->WaitUntilSubscribed(kMustHappen), IsOk());
  EXPECT_THAT(watch->Next(absl::Milliseconds(100)), StatusIs(absl::StatusCode::kDeadlineExceeded));
  StoreFrame(1, 0.1);
  absl::StatusOr<ElevationMapReply> map = watch->Next(kMustHappen);
  ASSERT_THAT(map, IsOk());
  EXPECT_NEAR(MeanKnownElevation(map->map), 0.1, 0.02);
}

TEST_F(ElevationMapWatchTest, BadRequestIsInvalidArgumentNamingTheField) {
  v1::MapRequest request = WorldSquare();
  request.set_resolution_m(-1.0);
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(request);
  EXPECT_THAT(watch->WaitUntilSubscribed(kMustHappen),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("resolution_m")));
  EXPECT_THAT(watch->Next(kMustHappen),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("WatchElevationMap")));
}

TEST_F(ElevationMapWatchTest, CancelEndsTheWatchCancelled) {
  StoreFrame(1, 0.0);
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
  ASSERT_THAT(watch->Next(kMustHappen), IsOk());
  watch->Cancel();
  EXPECT_THAT(watch->Next(kMustHappen), StatusIs(absl::StatusCode::kCancelled));
  watch.reset();
  // The server side is gone too, within a bound.
  const absl::Time deadline = absl::Now() + kMustHappen;
  while (server_->service().watch_counters().open != 0 && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(5));
  }
  EXPECT_EQ(server_->service().watch_counters().open, 0);
}

TEST_F(ElevationMapWatchTest, DestroyingAWatchWithAnUntakenMapDoesNotHang) {
  StoreFrame(1, 0.0);
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
  ASSERT_THAT(watch->WaitUntilSubscribed(kMustHappen), IsOk());
  StoreFrame(2, 0.1);  // maps arrive that nobody takes
  watch.reset();       // cancels and waits for the call to end
  SUCCEED();
}

// Cancel may come while a read is in flight and its map already on the way:
// the read then succeeds, and the watch must still let the call end (it
// used to wait for a failed read that never came, and hung).
TEST_F(ElevationMapWatchTest, DestroyingAWatchWhileItsFirstMapArrivesDoesNotHang) {
  StoreFrame(1, 0.0);
  // Fewer than the server's cap on watches (64), which it frees a little
  // after each cancel.
  for (int attempt = 0; attempt < 40; ++attempt) {
    std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
    ASSERT_THAT(watch->WaitUntilSubscribed(kMustHappen), IsOk());
    if (attempt % 2 == 1) absl::SleepFor(absl::Microseconds(50 * (attempt % 7)));
    watch.reset();  // a hang here is this test's failure (CTest's timeout)
  }
  const absl::Time deadline = absl::Now() + kMustHappen;
  while (server_->service().watch_counters().open != 0 && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(5));
  }
  EXPECT_EQ(server_->service().watch_counters().open, 0);
}

// The call's context holds the channel. Were its last reference dropped on
// one of gRPC's callback threads (the watch's reactor ending after the
// watch and the client are gone), the channel would be destroyed there,
// where gRPC cannot join its own thread (grpc/grpc#32584): a program that
// ended a watch and exited at once crashed now and then. So the watch hands
// everything back on the thread that destroys it, every time.
TEST_F(ElevationMapWatchTest, DestroyingAWatchReleasesItsChannelOnTheCallersThread) {
  StoreFrame(1, 0.0);
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::shared_ptr<grpc::Channel> channel = server_->InProcessChannel();
    const std::weak_ptr<grpc::Channel> channel_alive = channel;
    auto client = std::make_unique<TerrainMapClient>(std::move(channel));
    std::unique_ptr<ElevationMapWatch> watch = client->WatchElevationMap(WorldSquare());
    ASSERT_THAT(watch->Next(kMustHappen), IsOk());
    client.reset();
    ASSERT_FALSE(channel_alive.expired()) << "the watch's call holds the channel";
    watch.reset();
    ASSERT_TRUE(channel_alive.expired())
        << "attempt " << attempt << ": the channel outlived the watch, left to a gRPC thread";
  }
}

TEST_F(ElevationMapWatchTest, ServerShutdownEndsTheWatchUnavailable) {
  StoreFrame(1, 0.0);
  std::unique_ptr<ElevationMapWatch> watch = client_->WatchElevationMap(WorldSquare());
  ASSERT_THAT(watch->Next(kMustHappen), IsOk());
  server_->Shutdown(absl::Seconds(30));
  EXPECT_THAT(watch->Next(kMustHappen),
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr("shutting down")));
}

}  // namespace
}  // namespace locus::client
