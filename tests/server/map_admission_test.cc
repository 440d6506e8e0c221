// Map admission by the work queued (MapAdmission), alone and in the real
// in-process server: cheap maps are not refused for the count of requests
// waiting, expensive queues shed with the time to come back, and the
// refusal says so in the message, a google.rpc.RetryInfo and gRPC's
// grpc-retry-pushback-ms trailer.

#include "server/map_admission.h"

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "gtest/gtest.h"
#include "proto/status_details.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using testing::kFrontSquareMapRequest;
using testing::ParseText;

constexpr uint64_t kFootholdUnits = 1600 * 3 + 2000;  // MapWorkUnits(1600, 3)

TEST(MapAdmission, WeighsAMapByItsCellsAndFrames) {
  EXPECT_EQ(MapWorkUnits(1600, 3), kFootholdUnits);
  EXPECT_EQ(MapWorkUnits(1600, 0), MapWorkUnits(1600, 1));  // no frame: still a map to send
  EXPECT_LT(MapWorkUnits(1600, 3), MapWorkUnits(160'000, 100));
}

TEST(MapAdmission, AnEmptyQueueAdmitsAnyMap) {
  MapAdmission admission(2, absl::Milliseconds(1));
  EXPECT_THAT(admission.Admit("GetElevationMap", MapWorkUnits(16'000'000, 256)), IsOk());
  EXPECT_GT(admission.EstimatedWait(), absl::Milliseconds(1));
}

TEST(MapAdmission, ManyCheapMapsFitWhereAFewExpensiveOnesDoNot) {
  MapAdmission admission(2, absl::Milliseconds(250));
  // 200 foothold maps: far beyond a count cap of 16, a few ms of work.
  for (int i = 0; i < 200; ++i) {
    ASSERT_THAT(admission.Admit("GetElevationMap", kFootholdUnits), IsOk()) << i;
  }
  for (int i = 0; i < 200; ++i) admission.Leave(kFootholdUnits);
  EXPECT_EQ(admission.queued_units(), 0u);
  // Site maps of 160,000 cells x 100 frames: the second would wait past 250 ms.
  const uint64_t site = MapWorkUnits(160'000, 100);
  EXPECT_THAT(admission.Admit("GetElevationMap", site), IsOk());
  const absl::Status refused = admission.Admit("GetElevationMap", site);
  EXPECT_THAT(refused, StatusIs(absl::StatusCode::kResourceExhausted, HasSubstr("250ms")));
  const std::optional<absl::Duration> retry = proto::RetryDelayOf(refused);
  ASSERT_TRUE(retry.has_value());
  EXPECT_GE(*retry, absl::Milliseconds(10));
}

TEST(MapAdmission, AQueuePastItsBoundClosesBeforeParsingAndReopensAsItDrains) {
  MapAdmission admission(1, absl::Milliseconds(5));
  EXPECT_THAT(admission.CheckOpen("GetElevationMap"), IsOk());
  const uint64_t big = MapWorkUnits(1'000'000, 10);  // about 1.5 s at the initial rate
  ASSERT_THAT(admission.Admit("GetElevationMap", big), IsOk());
  const absl::Status closed = admission.CheckOpen("GetElevationMap");
  EXPECT_THAT(closed, StatusIs(absl::StatusCode::kResourceExhausted));
  // Come back after about the queue's wait beyond the bound.
  EXPECT_GT(*proto::RetryDelayOf(closed), absl::Seconds(1));
  admission.Leave(big);
  EXPECT_THAT(admission.CheckOpen("GetElevationMap"), IsOk());
}

TEST(MapAdmission, TheRateLearnsFromMeasuredMaps) {
  MapAdmission admission(1, absl::Milliseconds(100));
  ASSERT_THAT(admission.Admit("GetElevationMap", kFootholdUnits), IsOk());
  const absl::Duration before = admission.EstimatedWait();
  // Maps ten times slower than assumed (a loaded machine): the same queue
  // now waits longer.
  for (int i = 0; i < 100; ++i) {
    admission.Record(kFootholdUnits, 10 * before);
  }
  EXPECT_GT(admission.EstimatedWait(), 5 * before);
}

TEST(RetryDelayDetails, TravelAsRetryInfoAndComeBack) {
  const absl::Status status =
      proto::WithRetryDelay(absl::ResourceExhaustedError("busy"), absl::Milliseconds(1250));
  const google::rpc::Status wire = proto::StatusToRpcStatus(status);
  google::rpc::RetryInfo retry;
  ASSERT_EQ(wire.details_size(), 1);
  ASSERT_TRUE(wire.details(0).UnpackTo(&retry));
  EXPECT_EQ(retry.retry_delay().seconds(), 1);
  EXPECT_EQ(retry.retry_delay().nanos(), 250'000'000);
  const absl::Status back = proto::StatusFromRpcStatus(wire);
  EXPECT_THAT(back, StatusIs(absl::StatusCode::kResourceExhausted, "busy"));
  EXPECT_EQ(proto::RetryDelayOf(back), absl::Milliseconds(1250));
  EXPECT_FALSE(proto::RetryDelayOf(absl::ResourceExhaustedError("busy")).has_value());
}

class MapAdmissionServiceTest : public ::testing::Test {
 protected:
  void Start(int max_map_queue_ms) {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.map_workers = 1;
    options.max_map_queue_ms = max_map_queue_ms;
    auto server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    stub_ = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    const testing::StreamResult streamed =
        testing::StreamAll(*stub_, {testing::MakePlaneFrameProto({.frame_id = 1})});
    ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
  }

  // Holds the only map worker until release_ is notified.
  void OccupyTheWorker() {
    absl::Notification started;
    ASSERT_TRUE(server_->map_pool().TrySubmit([&started, release = release_] {
      started.Notify();
      release->WaitForNotification();
    }));
    started.WaitForNotification();
  }

  struct Outcome {
    grpc::Status status;
    std::string pushback_ms;
  };

  // `count` maps at once, each on its own thread; returns once `queued` of
  // them wait in the map queue (the rest were answered), then frees the
  // worker and collects them all.
  std::vector<Outcome> Burst(int count) {
    std::vector<Outcome> outcomes(count);
    std::atomic<int> answered = 0;
    std::vector<std::thread> threads;
    for (int i = 0; i < count; ++i) {
      threads.emplace_back([this, &outcomes, &answered, i] {
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
        v1::ElevationMap map;
        outcomes[i].status = stub_->GetElevationMap(
            &context, ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map);
        const auto& trailers = context.GetServerTrailingMetadata();
        if (auto it = trailers.find(proto::kRetryPushbackMetadataKey); it != trailers.end()) {
          outcomes[i].pushback_ms = std::string(it->second.data(), it->second.size());
        }
        ++answered;
      });
    }
    while (server_->map_pool().queued() + answered.load() < count) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    release_->Notify();
    for (std::thread& thread : threads) thread.join();
    return outcomes;
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
  std::shared_ptr<absl::Notification> release_ = std::make_shared<absl::Notification>();
};

TEST_F(MapAdmissionServiceTest, ABurstOfCheapMapsBeyondSixteenIsServedWhole) {
  Start(/*max_map_queue_ms=*/250);
  OccupyTheWorker();
  // 40 waiting at once: a queue of 16 requests refused 24 of them.
  for (const Outcome& outcome : Burst(40)) {
    EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  }
}

TEST_F(MapAdmissionServiceTest, AQueueOfWorkPastTheBoundShedsWithTheTimeToComeBack) {
  Start(/*max_map_queue_ms=*/1);
  OccupyTheWorker();
  int served = 0, shed = 0;
  for (const Outcome& outcome : Burst(20)) {
    if (outcome.status.ok()) {
      ++served;
      continue;
    }
    ++shed;
    EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(outcome.status.error_message(), HasSubstr("retry in"));
    int64_t ms = 0;
    EXPECT_TRUE(absl::SimpleAtoi(outcome.pushback_ms, &ms)) << "'" << outcome.pushback_ms << "'";
    EXPECT_GE(ms, 10);
    google::rpc::Status details;
    ASSERT_TRUE(details.ParseFromString(outcome.status.error_details()));
    EXPECT_EQ(proto::RetryDelayOf(proto::StatusFromRpcStatus(details)), absl::Milliseconds(ms));
  }
  EXPECT_GE(served, 1);  // an empty queue admits
  EXPECT_GE(shed, 1);
  // GetStats counts the admission's refusals as maps shed (the pool's
  // queue, 1,024 deep, refused none).
  grpc::ClientContext context;
  v1::Stats stats;
  ASSERT_TRUE(stub_->GetStats(&context, v1::StatsRequest(), &stats).ok());
  EXPECT_EQ(stats.maps_shed(), uint64_t(shed));
  EXPECT_EQ(server_->map_pool().refused(), 0u);
}

}  // namespace
}  // namespace locus::server
