// WatchElevationMap on the real server (in-memory store, in-process
// channel), through the generated stub: when maps come, what they hold, how
// bursts coalesce, and how a watch ends.

#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/elevation_map.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "proto/watch_metadata.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using testing::kFrontSquareMapRequest;
using ::testing::Lt;
using testing::MakePlaneFrameProto;
using testing::ParseText;
using testing::PlaneFrameOptions;
using ::testing::SizeIs;

// Bound on every wait for something that must happen; reached only when a
// test fails.
constexpr absl::Duration kMustHappen = absl::Seconds(20);
// How long a test waits to see that something does not happen: longer
// than any minimum interval below.
constexpr absl::Duration kMustNotHappen = absl::Milliseconds(300);

ServerOptions TestOptions() {
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  options.map_workers = 2;
  options.watch_min_interval_ms = 0;  // tests of the interval set their own
  return options;
}

// Frame `id`, acquired at `id` seconds, of flat ground at `ground_z_m`,
// the body at `body_x_m` heading +x.
v1::Frame PlaneFrame(uint64_t id, double ground_z_m = 0.0, double body_x_m = 0.0) {
  PlaneFrameOptions options;
  options.frame_id = id;
  options.acquired_ns = 1'000'000'000LL * static_cast<int64_t>(id);
  options.body_position_m = Eigen::Vector3d(body_x_m, 0.0, ground_z_m + 1.0);
  options.ground_z_m = ground_z_m;
  return MakePlaneFrameProto(options);
}

// Mean elevation of the KNOWN cells (NaN when none).
double MeanKnownElevation(const v1::ElevationMap& wire) {
  absl::StatusOr<core::ElevationMap> map = proto::ElevationMapFromProto(wire);
  EXPECT_THAT(map, IsOk());
  if (!map.ok()) return std::nan("");
  double sum = 0.0;
  int known = 0;
  for (std::size_t i = 0; i < map->label.size(); ++i) {
    if (map->LabelAt(i) != core::CellLabel::kKnown) continue;
    sum += map->elevation_m[i];
    ++known;
  }
  return known > 0 ? sum / known : std::nan("");
}

// One WatchElevationMap call read by its own thread, so that a test can
// wait for the next map with a bound.
class WatchCall {
 public:
  WatchCall(v1::TerrainMapService::Stub& stub, const v1::MapRequest& request) {
    reader_ = stub.WatchElevationMap(&context_, request);
    reading_ = std::thread([this] { ReadAll(); });
  }
  ~WatchCall() {
    context_.TryCancel();
    reading_.join();
  }

  // True once the server has marked the watch accepted in its initial
  // metadata; false when the call ended without (or nothing came in time).
  bool WaitUntilSubscribed() {
    absl::MutexLock lock(&mutex_);
    const auto subscribed_or_ended = [this]() { return subscribed_ || ended_; };
    mutex_.AwaitWithTimeout(absl::Condition(&subscribed_or_ended), kMustHappen);
    return subscribed_;
  }
  // The next map not yet taken; nullopt when none comes within `timeout`.
  std::optional<v1::ElevationMap> Next(absl::Duration timeout = kMustHappen) {
    absl::MutexLock lock(&mutex_);
    const auto ready = [this]() { return !maps_.empty() || ended_; };
    mutex_.AwaitWithTimeout(absl::Condition(&ready), timeout);
    if (maps_.empty()) return std::nullopt;
    v1::ElevationMap map = std::move(maps_.front());
    maps_.pop_front();
    return map;
  }
  // Maps received and not yet taken.
  int buffered() {
    absl::MutexLock lock(&mutex_);
    return static_cast<int>(maps_.size());
  }
  // The call's status once it ends; DEADLINE_EXCEEDED (ours) if it does not.
  grpc::Status AwaitEnd(absl::Duration timeout = kMustHappen) {
    absl::MutexLock lock(&mutex_);
    if (!mutex_.AwaitWithTimeout(absl::Condition(&ended_), timeout)) {
      return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "test: the watch did not end");
    }
    return status_;
  }
  void Cancel() { context_.TryCancel(); }

 private:
  void ReadAll() {
    reader_->WaitForInitialMetadata();
    const bool accepted =
        context_.GetServerInitialMetadata().count(proto::kWatchAcceptedMetadataKey) > 0;
    {
      absl::MutexLock lock(&mutex_);
      subscribed_ = accepted;
    }
    v1::ElevationMap map;
    while (reader_->Read(&map)) {
      absl::MutexLock lock(&mutex_);
      maps_.push_back(map);
    }
    grpc::Status status = reader_->Finish();
    absl::MutexLock lock(&mutex_);
    status_ = status;
    ended_ = true;
  }

  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<v1::ElevationMap>> reader_;
  absl::Mutex mutex_;
  std::deque<v1::ElevationMap> maps_ ABSL_GUARDED_BY(mutex_);
  bool subscribed_ ABSL_GUARDED_BY(mutex_) = false;
  bool ended_ ABSL_GUARDED_BY(mutex_) = false;
  grpc::Status status_ ABSL_GUARDED_BY(mutex_);
  std::thread reading_;
};

class MapWatchTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer(TestOptions()); }

  void StartServer(const ServerOptions& options) {
    stub_.reset();
    server_.reset();
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    stub_ = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  }

  // Streams the frames and checks each was stored. Each frame's listeners
  // have run by the time its ack arrives.
  void Store(const std::vector<v1::Frame>& frames) {
    testing::StreamResult result = testing::StreamAll(*stub_, frames);
    ASSERT_TRUE(result.status.ok()) << result.status.error_message();
    ASSERT_THAT(result.acks, SizeIs(frames.size()));
    for (const v1::FrameAck& ack : result.acks) {
      ASSERT_EQ(ack.status().code(), 0) << ack.status().message();
    }
  }

  std::unique_ptr<WatchCall> Watch(const std::string& request_text = kFrontSquareMapRequest) {
    return std::make_unique<WatchCall>(*stub_, ParseText<v1::MapRequest>(request_text));
  }

  internal::MapWatchCounters Counters() { return server_->service().watch_counters(); }

  // Occupies every map thread until the returned notification is notified
  // (shared with the tasks: a worker may wake after the test body ends).
  std::shared_ptr<absl::Notification> BlockMapThreads() {
    auto release = std::make_shared<absl::Notification>();
    // One at a time, each started before the next, so that none waits in
    // the queue (which may hold a single task).
    for (int i = 0; i < server_->map_pool().threads(); ++i) {
      auto started = std::make_shared<absl::Notification>();
      EXPECT_TRUE(server_->map_pool().TrySubmit([release, started] {
        started->Notify();
        release->WaitForNotification();
      }));
      EXPECT_TRUE(started->WaitForNotificationWithTimeout(kMustHappen));
    }
    return release;
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

TEST_F(MapWatchTest, FirstMapArrivesAtOnceFromTheFramesStored) {
  Store({PlaneFrame(1)});
  auto watch = Watch();
  std::optional<v1::ElevationMap> first = watch->Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->rows(), 10u);
  EXPECT_EQ(first->cols(), 10u);
  EXPECT_EQ(first->reference_frame(), v1::REFERENCE_FRAME_WORLD);
  EXPECT_EQ(first->stats().images_examined(), 1u);
  EXPECT_EQ(first->stats().cells_known(), 100u);
  EXPECT_NEAR(MeanKnownElevation(*first), 0.0, 0.02);
}

TEST_F(MapWatchTest, WithNoFrameStoredTheFirstMapWaitsForAFrameThatSeesTheRegion) {
  auto watch = Watch();
  ASSERT_TRUE(watch->WaitUntilSubscribed());
  EXPECT_FALSE(watch->Next(kMustNotHappen).has_value());

  Store({PlaneFrame(1, /*ground_z_m=*/0.2)});
  std::optional<v1::ElevationMap> first = watch->Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->stats().images_examined(), 1u);
  EXPECT_NEAR(MeanKnownElevation(*first), 0.2, 0.02);
}

TEST_F(MapWatchTest, AFrameThatSeesTheRegionBringsAMapThatReflectsIt) {
  Store({PlaneFrame(1, /*ground_z_m=*/0.0)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());

  Store({PlaneFrame(2, /*ground_z_m=*/0.3)});  // the ground rose: newest wins
  std::optional<v1::ElevationMap> second = watch->Next();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->stats().images_examined(), 2u);
  EXPECT_NEAR(MeanKnownElevation(*second), 0.3, 0.02);
  EXPECT_EQ(Counters().frames_triggering, 1u);
}

TEST_F(MapWatchTest, AFrameFarAwayBringsNoMap) {
  Store({PlaneFrame(1)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());

  Store({PlaneFrame(2, 0.0, /*body_x_m=*/100.0)});
  // Decided before the frame was acked: ignored, nothing scheduled.
  EXPECT_EQ(Counters().frames_ignored, 1u);
  EXPECT_EQ(Counters().frames_triggering, 0u);
  EXPECT_FALSE(watch->Next(kMustNotHappen).has_value());

  // The watch is still live: a frame that sees the region still counts.
  Store({PlaneFrame(3, 0.1)});
  std::optional<v1::ElevationMap> next = watch->Next();
  ASSERT_TRUE(next.has_value());
  EXPECT_NEAR(MeanKnownElevation(*next), 0.1, 0.02);
}

TEST_F(MapWatchTest, ABurstOfFramesGivesFewerMapsAndTheLastHoldsTheNewestFrame) {
  Store({PlaneFrame(1)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());

  // The burst lands while the map threads are busy (as when maps are slow):
  // every frame asks for a map, one build is queued.
  constexpr int kBurst = 6;
  std::shared_ptr<absl::Notification> release = BlockMapThreads();
  std::vector<v1::Frame> burst;
  for (int i = 0; i < kBurst; ++i) burst.push_back(PlaneFrame(2 + i, 0.1 * (i + 1)));
  Store(burst);
  EXPECT_EQ(Counters().frames_triggering, static_cast<uint64_t>(kBurst));
  release->Notify();

  int maps_after_burst = 0;
  std::optional<v1::ElevationMap> last;
  while (std::optional<v1::ElevationMap> map = watch->Next(kMustNotHappen)) {
    ++maps_after_burst;
    last = std::move(map);
  }
  EXPECT_THAT(maps_after_burst, Lt(kBurst));
  EXPECT_EQ(maps_after_burst, 1);  // the queued build took every frame of the burst
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->stats().images_examined(), static_cast<uint32_t>(1 + kBurst));
  EXPECT_NEAR(MeanKnownElevation(*last), 0.1 * kBurst, 0.02);
}

TEST_F(MapWatchTest, MapsOfOneWatchAreAtLeastTheMinimumIntervalApart) {
  ServerOptions options = TestOptions();
  options.watch_min_interval_ms = 400;
  StartServer(options);
  Store({PlaneFrame(1)});
  const absl::Time opened = absl::Now();  // before the first build starts
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());
  Store({PlaneFrame(2, 0.1)});
  std::optional<v1::ElevationMap> second = watch->Next();
  ASSERT_TRUE(second.has_value());
  EXPECT_GE(absl::Now() - opened, absl::Milliseconds(400));
  EXPECT_NEAR(MeanKnownElevation(*second), 0.1, 0.02);
}

TEST_F(MapWatchTest, BadRequestIsInvalidArgumentNamingTheField) {
  v1::MapRequest zero_resolution = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  zero_resolution.set_resolution_m(0.0);
  WatchCall zero(*stub_, zero_resolution);
  grpc::Status status = zero.AwaitEnd();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("resolution_m"));

  auto two_vertices = Watch(R"pb(
    polygon { x_m: 0 y_m: 0 }
    polygon { x_m: 1 y_m: 0 }
    resolution_m: 0.1
    reference_frame: REFERENCE_FRAME_WORLD
  )pb");
  status = two_vertices->AwaitEnd();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("polygon"));

  v1::MapRequest body_at = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  body_at.set_reference_frame(v1::REFERENCE_FRAME_BODY_AT);
  WatchCall no_pose(*stub_, body_at);
  status = no_pose.AwaitEnd();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("pose_in_world"));
  EXPECT_EQ(Counters().open, 0);
}

TEST_F(MapWatchTest, BodyCurrentFollowsTheNewestFrameMapByMap) {
  Store({PlaneFrame(1, 0.0, /*body_x_m=*/0.0)});
  std::string body_region = kFrontSquareMapRequest;
  body_region.replace(body_region.find("REFERENCE_FRAME_WORLD"), 21,
                      "REFERENCE_FRAME_BODY_CURRENT");
  auto watch = Watch(body_region);
  std::optional<v1::ElevationMap> first = watch->Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_NEAR(first->map_in_world().translation_m().x(), 0.0, 1e-9);

  Store({PlaneFrame(2, 0.0, /*body_x_m=*/0.7)});
  std::optional<v1::ElevationMap> second = watch->Next();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->reference_frame(), v1::REFERENCE_FRAME_BODY_CURRENT);
  EXPECT_NEAR(second->map_in_world().translation_m().x(), 0.7, 1e-9);
  // Elevation along the body's z: the body is 1 m above the ground.
  EXPECT_NEAR(MeanKnownElevation(*second), -1.0, 0.02);
}

TEST_F(MapWatchTest, FramesOfAnotherSourceAreIgnored) {
  Store({PlaneFrame(1)});
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_source_id("test-scanner");
  WatchCall watch(*stub_, request);
  ASSERT_TRUE(watch.Next().has_value());
  v1::Frame other = PlaneFrame(2, 0.3);
  other.set_source_id("other-scanner");
  Store({other});
  EXPECT_FALSE(watch.Next(kMustNotHappen).has_value());
  EXPECT_EQ(Counters().frames_triggering, 0u);
}

TEST_F(MapWatchTest, ClientCancelEndsTheWatchAndFreesItsPlace) {
  Store({PlaneFrame(1)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());
  EXPECT_EQ(Counters().open, 1);
  watch->Cancel();
  EXPECT_EQ(watch->AwaitEnd().error_code(), grpc::StatusCode::CANCELLED);
  // The server side ends too (its place is freed), within a bound.
  const absl::Time deadline = absl::Now() + kMustHappen;
  while (Counters().open != 0 && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(5));
  EXPECT_EQ(Counters().open, 0);
  // Frames after the cancel reach no listener of that watch.
  Store({PlaneFrame(2, 0.1)});
  EXPECT_EQ(Counters().frames_triggering, 0u);
}

TEST_F(MapWatchTest, WatchesBeyondTheCapAreResourceExhausted) {
  ServerOptions options = TestOptions();
  options.max_watches = 1;
  StartServer(options);
  auto first = Watch();
  ASSERT_TRUE(first->WaitUntilSubscribed());
  auto second = Watch();
  EXPECT_FALSE(second->WaitUntilSubscribed());  // not marked accepted
  grpc::Status status = second->AwaitEnd();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("max_watches"));

  first->Cancel();
  ASSERT_EQ(first->AwaitEnd().error_code(), grpc::StatusCode::CANCELLED);
  const absl::Time deadline = absl::Now() + kMustHappen;
  while (Counters().open != 0 && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(5));
  auto third = Watch();
  ASSERT_TRUE(third->WaitUntilSubscribed());
  Store({PlaneFrame(1)});
  EXPECT_TRUE(third->Next().has_value());
}

TEST_F(MapWatchTest, AFullMapQueueDelaysTheMapButKeepsTheWatch) {
  ServerOptions options = TestOptions();
  options.map_queue_capacity = 1;
  StartServer(options);
  Store({PlaneFrame(1)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());

  std::shared_ptr<absl::Notification> release = BlockMapThreads();
  ASSERT_TRUE(server_->map_pool().TrySubmit([release] { release->WaitForNotification(); }));
  Store({PlaneFrame(2, 0.2)});  // no room for its build
  const absl::Time deadline = absl::Now() + kMustHappen;
  while (Counters().pool_full_retries < 2 && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(5));
  }
  EXPECT_GE(Counters().pool_full_retries, 2u);  // tried, and tried again
  release->Notify();

  std::optional<v1::ElevationMap> map = watch->Next();
  ASSERT_TRUE(map.has_value());
  EXPECT_NEAR(MeanKnownElevation(*map), 0.2, 0.02);
}

TEST_F(MapWatchTest, ShutdownEndsOpenWatchesUnavailableWithoutWaitingOutTheGrace) {
  ServerOptions options = TestOptions();
  options.watch_min_interval_ms = 60'000;  // the second watch's next map waits on a timer
  StartServer(options);
  auto idle = Watch();  // nothing stored yet: waiting for a frame
  ASSERT_TRUE(idle->WaitUntilSubscribed());
  Store({PlaneFrame(1)});
  ASSERT_TRUE(idle->Next().has_value());
  auto waiting = Watch();
  ASSERT_TRUE(waiting->Next().has_value());
  Store({PlaneFrame(2, 0.1)});  // both now wait a minute for their next map

  const absl::Time started = absl::Now();
  server_->Shutdown(absl::Seconds(30));
  EXPECT_LT(absl::Now() - started, absl::Seconds(10));  // well inside the grace
  for (WatchCall* watch : {idle.get(), waiting.get()}) {
    grpc::Status status = watch->AwaitEnd();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("shutting down"));
  }
}

TEST_F(MapWatchTest, DestroyingTheServerWithAnOpenWatchDoesNotHang) {
  Store({PlaneFrame(1)});
  auto watch = Watch();
  ASSERT_TRUE(watch->Next().has_value());
  server_.reset();  // Shutdown with no grace, then teardown
  EXPECT_NE(watch->AwaitEnd().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

}  // namespace
}  // namespace locus::server
