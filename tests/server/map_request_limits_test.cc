// GetElevationMap and WatchElevationMap against the server's hard limits: a
// map too large to send in one reply is refused before any work, naming the
// limit, and a map whose client gave up (deadline or cancellation) stops
// within a few tiles and frees its worker for the next request.

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using testing::kFrontSquareMapRequest;
using testing::MakePlaneFrameProto;
using testing::ParseText;
using testing::PlaneFrameOptions;
using ::testing::SizeIs;

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A WORLD square [0, side_m]^2 at `resolution_m`: (side_m / resolution_m)^2 cells.
v1::MapRequest SquareMapRequest(double side_m, double resolution_m) {
  v1::MapRequest request;
  for (auto [x, y] : {std::pair{0.0, 0.0}, {side_m, 0.0}, {side_m, side_m}, {0.0, side_m}}) {
    v1::Point2* vertex = request.add_polygon();
    vertex->set_x_m(x);
    vertex->set_y_m(y);
  }
  request.set_resolution_m(resolution_m);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  return request;
}

// The ground the plane frames see, 8 m x 8 m at 8 mm, fused: 1,000 x 1,000
// cells of real work, seconds of it (tens on a loaded machine), after a
// set-up short beside it.
v1::MapRequest ExpensiveMapRequest() {
  v1::MapRequest request = SquareMapRequest(8.0, 0.008);
  for (v1::Point2& vertex : *request.mutable_polygon()) vertex.set_y_m(vertex.y_m() - 4.0);
  request.set_policy(v1::MAP_POLICY_FUSED);
  return request;
}

class MapRequestLimitsTest : public ::testing::Test {
 protected:
  void StartServer(int map_workers) {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.map_workers = map_workers;
    // These tests time how soon a map stops; at the default nice 19 the map
    // thread gets almost no CPU while CTest runs other tests beside it (a
    // 300 ms-deadline map ran 1.57 s), which times the scheduler instead.
    options.map_nice = 0;
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    stub_ = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  }

  grpc::Status GetMap(const v1::MapRequest& request, std::chrono::milliseconds timeout,
                      v1::ElevationMap* map) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + timeout);
    return stub_->GetElevationMap(&context, request, map);
  }

  void StreamPlaneFrames(int count) { testing::StreamPlaneWalk(*stub_, count); }

  // Waits (up to 30 s) until no map task runs or waits: how long it took.
  double MillisecondsUntilMapPoolIdle() {
    const Clock::time_point start = Clock::now();
    while (server_->map_pool().running() + server_->map_pool().queued() > 0 &&
           Clock::now() - start < std::chrono::seconds(30)) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return MillisecondsSince(start);
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

TEST_F(MapRequestLimitsTest, AMapTooLargeToSendIsInvalidArgumentNamingTheLimit) {
  StartServer(1);
  // 40 m x 40 m at 1 cm: 16,000,000 cells, 208 MB on the wire, against the
  // server's 64 MiB message limit.
  v1::ElevationMap map;
  const Clock::time_point start = Clock::now();
  const grpc::Status status = GetMap(SquareMapRequest(40.0, 0.01), std::chrono::seconds(60), &map);
  std::printf("refused in %.1f ms\n", MillisecondsSince(start));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("4000 x 4000 = 16000000 cells"));
  EXPECT_THAT(status.error_message(), HasSubstr("a reply of 208"));
  EXPECT_THAT(status.error_message(), HasSubstr("67108864 bytes"));
  EXPECT_THAT(status.error_message(), HasSubstr("resolution_m"));

  grpc::ClientContext context;
  v1::Stats stats;
  ASSERT_TRUE(stub_->GetStats(&context, v1::StatsRequest(), &stats).ok());
  EXPECT_EQ(stats.maps_built(), 0u);
}

TEST_F(MapRequestLimitsTest, AMapJustUnderTheReplyLimitIsServed) {
  StartServer(1);
  // 2000 x 2000 cells: 52 MB on the wire, under 64 MiB. No frame: all UNKNOWN.
  v1::ElevationMap map;
  const grpc::Status status = GetMap(SquareMapRequest(20.0, 0.01), std::chrono::seconds(60), &map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(map.rows(), 2000u);
  EXPECT_EQ(map.cols(), 2000u);
}

TEST_F(MapRequestLimitsTest, AWatchOfAMapTooLargeToSendEndsAtOnceWithInvalidArgument) {
  StartServer(1);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  std::unique_ptr<grpc::ClientReader<v1::ElevationMap>> reader =
      stub_->WatchElevationMap(&context, SquareMapRequest(40.0, 0.01));
  v1::ElevationMap map;
  EXPECT_FALSE(reader->Read(&map));
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("67108864 bytes"));
}

TEST_F(MapRequestLimitsTest, AMapPastItsDeadlineStopsAndFreesTheWorkerForTheNextRequest) {
  StartServer(1);
  StreamPlaneFrames(10);
  const v1::MapRequest big = ExpensiveMapRequest();

  v1::ElevationMap map;
  const grpc::Status status = GetMap(big, std::chrono::milliseconds(300), &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();

  // The next request, at once, on the only map worker.
  const Clock::time_point foothold_start = Clock::now();
  const grpc::Status foothold =
      GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), std::chrono::seconds(60), &map);
  const double foothold_ms = MillisecondsSince(foothold_start);
  std::printf("the next map was answered %.1f ms after the deadline\n", foothold_ms);
  EXPECT_TRUE(foothold.ok()) << foothold.error_message();
  EXPECT_GT(map.stats().cells_known(), 0u);
  // A generous bound for a loaded 2-core machine: the unstopped map takes
  // seconds more.
  EXPECT_LT(foothold_ms, 1000.0);
}

TEST_F(MapRequestLimitsTest, AMapTheClientCancelsStopsAndFreesTheWorker) {
  StartServer(1);
  StreamPlaneFrames(10);
  const v1::MapRequest big = ExpensiveMapRequest();

  grpc::ClientContext context;
  v1::ElevationMap map;
  std::thread canceller([&context] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    context.TryCancel();
  });
  const grpc::Status status = stub_->GetElevationMap(&context, big, &map);
  canceller.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << status.error_message();
  const double worker_kept_ms = MillisecondsUntilMapPoolIdle();
  std::printf("worker busy %.1f ms after the cancellation\n", worker_kept_ms);
  // The same generous bound as for a deadline: 2-5 ms on a quiet machine;
  // the unstopped map takes seconds more.
  EXPECT_LT(worker_kept_ms, 1000.0);
}

}  // namespace
}  // namespace locus::server
