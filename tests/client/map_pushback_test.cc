// TerrainMapClient::GetElevationMap against a real in-process locus-server
// that sheds (one map worker held busy, a queue of work past
// --max_map_queue_ms): it comes back after the server's time to come back,
// within ClientOptions::map_pushback's attempts and the call's deadline, and
// returns a refusal that gives no such time at once. And PushbackWait, the
// rule alone.

#include "client/map_pushback.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/status_details.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr char kMethod[] = "/locus.v1.TerrainMapService/GetElevationMap";
constexpr absl::Duration kMustHappen = absl::Seconds(30);

const absl::Status kShed =
    proto::WithRetryDelay(absl::ResourceExhaustedError("busy"), absl::Milliseconds(100));

TEST(PushbackWait, WaitsTheServersDelayPlusItsJitter) {
  const MapPushbackRetry policy{.max_attempts = 4, .max_delay = absl::Seconds(1), .jitter = 0.5};
  EXPECT_EQ(PushbackWait(kShed, 1, absl::Seconds(10), policy, 0.0), absl::Milliseconds(100));
  EXPECT_EQ(PushbackWait(kShed, 3, absl::Seconds(10), policy, 0.5), absl::Milliseconds(125));
}

TEST(PushbackWait, ReturnsTheRefusalPastTheAttemptsTheDeadlineOrTheLongestWait) {
  const MapPushbackRetry policy{.max_attempts = 4, .max_delay = absl::Seconds(1), .jitter = 0.0};
  EXPECT_FALSE(PushbackWait(kShed, 4, absl::Seconds(10), policy, 0.0).has_value());
  EXPECT_FALSE(PushbackWait(kShed, 1, absl::Milliseconds(100), policy, 0.0).has_value());
  const absl::Status long_wait =
      proto::WithRetryDelay(absl::ResourceExhaustedError("busy"), absl::Seconds(5));
  EXPECT_FALSE(PushbackWait(long_wait, 1, absl::Seconds(10), policy, 0.0).has_value());
  EXPECT_FALSE(PushbackWait(kShed, 1, absl::Seconds(10), {.max_attempts = 1}, 0.0).has_value());
}

TEST(PushbackWait, OnlyARefusalWithATimeToComeBackIsTriedAgain) {
  const MapPushbackRetry policy;
  EXPECT_FALSE(
      PushbackWait(absl::ResourceExhaustedError("queue full"), 1, absl::Seconds(10), policy, 0.0)
          .has_value());
  EXPECT_FALSE(
      PushbackWait(proto::WithRetryDelay(absl::UnavailableError("down"), absl::Milliseconds(10)), 1,
                   absl::Seconds(10), policy, 0.0)
          .has_value());
}

class MapPushbackTest : public ::testing::Test {
 protected:
  void Start(int max_map_queue_ms, int map_queue_capacity = 1024) {
    server::ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.map_workers = 1;
    options.max_map_queue_ms = max_map_queue_ms;
    options.map_queue_capacity = map_queue_capacity;
    absl::StatusOr<std::unique_ptr<server::LocusServer>> server =
        server::LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    const server::testing::StreamResult streamed =
        server::testing::StreamAll(*stub, {server::testing::MakePlaneFrameProto({})});
    ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
  }

  void TearDown() override {
    Release();
    if (queued_.joinable()) queued_.join();
  }

  // 10,000 cells: about 1.8 ms of queued work at the admission's first rate.
  static v1::MapRequest Request() {
    v1::MapRequest request =
        server::testing::ParseText<v1::MapRequest>(server::testing::kFrontSquareMapRequest);
    request.set_resolution_m(0.01);
    return request;
  }

  // Holds the only map worker until release_, and queues one map behind it:
  // a map asked for now waits past a bound of 1 ms, and is shed.
  void MakeTheServerShed() {
    absl::Notification started;
    ASSERT_TRUE(server_->map_pool().TrySubmit([this, &started] {
      started.Notify();
      release_.WaitForNotification();
    }));
    started.WaitForNotification();
    queued_ = std::thread([this] {
      TerrainMapClient client(server_->InProcessChannel());
      queued_result_ = client.GetElevationMap(Request(), kMustHappen).status();
    });
    const absl::Time give_up = absl::Now() + kMustHappen;
    while (server_->map_pool().queued() < 1 && absl::Now() < give_up) {
      absl::SleepFor(absl::Milliseconds(1));
    }
    ASSERT_EQ(server_->map_pool().queued(), 1);
  }

  void Release() {
    if (!release_.HasBeenNotified()) release_.Notify();
  }

  uint64_t Refusals() const {
    return server_->rpc_metrics().handled(kMethod, "RESOURCE_EXHAUSTED");
  }

  // Waits until the server has counted `count` refusals (its count lands
  // as the status is sent, a moment after the client may have it).
  void AwaitRefusals(uint64_t count) const {
    const absl::Time give_up = absl::Now() + kMustHappen;
    while (Refusals() < count && absl::Now() < give_up) absl::SleepFor(absl::Milliseconds(1));
  }

  TerrainMapClient Client(MapPushbackRetry retry) const {
    ClientOptions options;
    options.map_pushback = retry;
    return TerrainMapClient(server_->InProcessChannel(), options);
  }

  std::unique_ptr<server::LocusServer> server_;
  absl::Notification release_;
  std::thread queued_;
  absl::Status queued_result_;
};

TEST_F(MapPushbackTest, AShedMapComesBackAfterTheServersDelayAndIsServed) {
  Start(/*max_map_queue_ms=*/1);
  MakeTheServerShed();
  TerrainMapClient client = Client({.max_attempts = 1000, .max_delay = absl::Seconds(1)});
  absl::StatusOr<ElevationMapReply> reply;
  std::thread caller([&] { reply = client.GetElevationMap(Request(), kMustHappen); });
  AwaitRefusals(1);
  Release();  // the worker free: the next attempt is admitted
  caller.join();
  EXPECT_THAT(reply, IsOk());
  EXPECT_GE(Refusals(), 1u);
}

TEST_F(MapPushbackTest, WithRetriesOffTheRefusalComesBackAtOnceWithItsTimeToComeBack) {
  Start(/*max_map_queue_ms=*/1);
  MakeTheServerShed();
  TerrainMapClient client = Client({.max_attempts = 1});
  const absl::StatusOr<ElevationMapReply> reply = client.GetElevationMap(Request(), kMustHappen);
  EXPECT_THAT(reply, StatusIs(absl::StatusCode::kResourceExhausted, HasSubstr("retry in")));
  const std::optional<absl::Duration> delay = proto::RetryDelayOf(reply.status());
  ASSERT_TRUE(delay.has_value());
  EXPECT_GE(*delay, absl::Milliseconds(10));
  AwaitRefusals(1);
  EXPECT_EQ(Refusals(), 1u);
}

TEST_F(MapPushbackTest, RetriesStopAfterMaxAttempts) {
  Start(/*max_map_queue_ms=*/1);
  MakeTheServerShed();
  TerrainMapClient client = Client({.max_attempts = 3, .max_delay = absl::Seconds(1)});
  EXPECT_THAT(client.GetElevationMap(Request(), kMustHappen),
              StatusIs(absl::StatusCode::kResourceExhausted));
  AwaitRefusals(3);
  absl::SleepFor(absl::Milliseconds(100));  // no fourth call is on its way
  EXPECT_EQ(Refusals(), 3u);
}

TEST_F(MapPushbackTest, RetriesEndWithTheRefusalBeforeTheCallsDeadline) {
  Start(/*max_map_queue_ms=*/1);
  MakeTheServerShed();
  TerrainMapClient client = Client({.max_attempts = 1'000'000, .max_delay = absl::Seconds(1)});
  const absl::Duration deadline = absl::Milliseconds(300);
  const absl::Time start = absl::Now();
  const absl::StatusOr<ElevationMapReply> reply = client.GetElevationMap(Request(), deadline);
  const absl::Duration took = absl::Now() - start;
  // The refusal says more than DEADLINE_EXCEEDED would: when to come back.
  EXPECT_THAT(reply, StatusIs(absl::StatusCode::kResourceExhausted));
  EXPECT_TRUE(proto::RetryDelayOf(reply.status()).has_value());
  EXPECT_GE(Refusals(), 2u);  // it did come back
  EXPECT_LT(took, deadline + absl::Seconds(5)) << "no wait crosses the deadline";
}

TEST_F(MapPushbackTest, ARefusalWithoutATimeToComeBackIsReturnedAtOnce) {
  // Admission takes any map (a bound of 100 s), but the count of maps that
  // may wait is 1: the second waiting map is refused for a full queue, with
  // no time to come back.
  Start(/*max_map_queue_ms=*/100'000, /*map_queue_capacity=*/1);
  MakeTheServerShed();
  TerrainMapClient client = Client({.max_attempts = 1000, .max_delay = absl::Seconds(1)});
  const absl::StatusOr<ElevationMapReply> reply = client.GetElevationMap(Request(), kMustHappen);
  EXPECT_THAT(reply, StatusIs(absl::StatusCode::kResourceExhausted, HasSubstr("queue is full")));
  EXPECT_FALSE(proto::RetryDelayOf(reply.status()).has_value());
  AwaitRefusals(1);
  absl::SleepFor(absl::Milliseconds(100));
  EXPECT_EQ(Refusals(), 1u);
}

}  // namespace
}  // namespace locus::client
