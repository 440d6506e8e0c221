// The real server (in-memory store unless said otherwise) driven through the
// generated stub, the way the bridge and the planners drive it.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "core/grid_geometry.h"
#include "core/polygon.h"
#include "core/pose.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "server/locus_server.h"
#include "storage/frame_store.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::AnyOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using testing::kFrontSquareMapRequest;
using testing::MakePlaneFrameProto;
using testing::ParseText;
using testing::PlaneFrameOptions;
using ::testing::SizeIs;

// In-process only, in-memory store, the rest as the program's defaults.
ServerOptions TestOptions() {
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  return options;
}

std::chrono::system_clock::time_point Deadline() {
  return std::chrono::system_clock::now() + std::chrono::seconds(60);
}

class TerrainMapServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer(TestOptions()); }

  void StartServer(ServerOptions options) {
    stub_.reset();
    server_.reset();
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    channel_ = server_->InProcessChannel();
    stub_ = v1::TerrainMapService::NewStub(channel_);
  }

  grpc::Status GetMap(const v1::MapRequest& request, v1::ElevationMap* map) {
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->GetElevationMap(&context, request, map);
  }

  v1::Stats GetStats() {
    grpc::ClientContext context;
    v1::Stats stats;
    EXPECT_TRUE(stub_->GetStats(&context, v1::StatsRequest(), &stats).ok());
    return stats;
  }

  void StreamPlaneFrames(int count) { testing::StreamPlaneWalk(*stub_, count); }

  std::unique_ptr<LocusServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

TEST_F(TerrainMapServiceTest, HealthCheckAnswersServingOverTcpOnAPickedPort) {
  ServerOptions options = TestOptions();
  options.listen_address = "127.0.0.1:0";
  StartServer(options);
  ASSERT_GT(server_->port(), 0);
  EXPECT_EQ(server_->address(), "127.0.0.1:" + std::to_string(server_->port()));
  std::shared_ptr<grpc::Channel> tcp =
      grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  EXPECT_EQ(testing::HealthCheck(tcp, ""), "SERVING");
  EXPECT_EQ(testing::HealthCheck(tcp, "locus.v1.TerrainMapService"), "SERVING");
}

TEST_F(TerrainMapServiceTest, ReflectionListsTerrainMapService) {
  absl::StatusOr<std::vector<std::string>> services = testing::ReflectionListServices(channel_);
  ASSERT_THAT(services, IsOk());
  EXPECT_THAT(*services, Contains("locus.v1.TerrainMapService"));
  EXPECT_THAT(*services, Contains("grpc.health.v1.Health"));
}

TEST_F(TerrainMapServiceTest, FrameWithWrongByteLengthsIsRefusedAndTheStreamGoesOn) {
  v1::Frame bad = MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 7});
  bad.mutable_range_counts()->resize(bad.range_counts().size() - 3);
  v1::Frame good = MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 8});

  testing::StreamResult result = testing::StreamAll(*stub_, {bad, good});

  EXPECT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_THAT(result.acks, SizeIs(2));
  EXPECT_EQ(result.acks[0].source_id(), "test-scanner");
  EXPECT_EQ(result.acks[0].frame_id(), 7u);
  EXPECT_EQ(result.acks[0].status().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(result.acks[0].status().message(), HasSubstr("range_counts"));
  EXPECT_EQ(result.acks[1].frame_id(), 8u);
  EXPECT_EQ(result.acks[1].status().code(), grpc::StatusCode::OK)
      << result.acks[1].status().message();
  EXPECT_FALSE(result.acks[1].duplicate());
  EXPECT_EQ(server_->image_queue().size(), 1u);
  const v1::Stats stats = GetStats();
  EXPECT_EQ(stats.images_acquired(), 2u);
  EXPECT_EQ(stats.frames_stored(), 1u);
  EXPECT_EQ(stats.frames_refused(), 1u);
}

TEST_F(TerrainMapServiceTest, InconsistentPosesAreRefusedNamingSensorInWorld) {
  v1::Frame frame = MakePlaneFrameProto();
  frame.mutable_sensor_in_world()->mutable_translation_m()->set_z(10.0);
  testing::StreamResult result = testing::StreamAll(*stub_, {frame});
  ASSERT_THAT(result.acks, SizeIs(1));
  EXPECT_EQ(result.acks[0].status().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(result.acks[0].status().message(), HasSubstr("sensor_in_world"));
  EXPECT_EQ(server_->image_queue().size(), 0u);
}

TEST_F(TerrainMapServiceTest, ResentFrameIsAckedDuplicateAndStoredOnce) {
  const v1::Frame frame = MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 3});
  testing::StreamResult first = testing::StreamAll(*stub_, {frame, frame});
  testing::StreamResult second = testing::StreamAll(*stub_, {frame});

  ASSERT_THAT(first.acks, SizeIs(2));
  ASSERT_THAT(second.acks, SizeIs(1));
  EXPECT_EQ(first.acks[0].status().code(), 0);
  EXPECT_FALSE(first.acks[0].duplicate());
  EXPECT_EQ(first.acks[1].status().code(), 0);
  EXPECT_TRUE(first.acks[1].duplicate());
  EXPECT_EQ(second.acks[0].status().code(), 0);
  EXPECT_TRUE(second.acks[0].duplicate());
  EXPECT_EQ(server_->image_queue().size(), 1u);
  EXPECT_EQ(GetStats().frames_stored(), 1u);
}

TEST_F(TerrainMapServiceTest, SameKeyWithOtherContentIsAckedAlreadyExistsAndNotStored) {
  const v1::Frame frame = MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 3});
  v1::Frame other = MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 3, .ground_z_m = 0.2});
  testing::StreamResult result = testing::StreamAll(*stub_, {frame, other, frame});

  ASSERT_THAT(result.acks, SizeIs(3));
  EXPECT_EQ(result.acks[0].status().code(), 0);
  EXPECT_EQ(result.acks[1].status().code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_THAT(result.acks[1].status().message(), HasSubstr("test-scanner/3"));
  EXPECT_FALSE(result.acks[1].duplicate());
  // The identical re-send after it is still a harmless duplicate.
  EXPECT_EQ(result.acks[2].status().code(), 0);
  EXPECT_TRUE(result.acks[2].duplicate());
  EXPECT_EQ(server_->image_queue().size(), 1u);
  const v1::Stats stats = GetStats();
  EXPECT_EQ(stats.frames_stored(), 1u);
  EXPECT_EQ(stats.frames_refused(), 1u);
}

TEST_F(TerrainMapServiceTest, AcksComeInTheOrderFramesWereSent) {
  std::vector<v1::Frame> frames;
  for (int i = 1; i <= 12; ++i) {
    v1::Frame frame = MakePlaneFrameProto(
        PlaneFrameOptions{.frame_id = static_cast<uint64_t>(i), .acquired_ns = 1000LL * i});
    if (i % 3 == 0) frame.clear_reflectance();  // refused on the gRPC thread
    frames.push_back(frame);
  }
  testing::StreamResult result = testing::StreamAll(*stub_, frames);
  ASSERT_TRUE(result.status.ok());
  ASSERT_THAT(result.acks, SizeIs(12));
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(result.acks[i].frame_id(), static_cast<uint64_t>(i + 1));
    EXPECT_EQ(result.acks[i].status().code() == 0, (i + 1) % 3 != 0) << i;
  }
  EXPECT_EQ(server_->image_queue().size(), 8u);
}

TEST_F(TerrainMapServiceTest, EmptyStreamFinishesOk) {
  testing::StreamResult result = testing::StreamAll(*stub_, {});
  EXPECT_TRUE(result.status.ok());
  EXPECT_THAT(result.acks, SizeIs(0));
}

TEST_F(TerrainMapServiceTest, BadPolygonOrResolutionIsInvalidArgumentAndHealthStillAnswers) {
  v1::ElevationMap map;
  grpc::Status two_vertices = GetMap(ParseText<v1::MapRequest>(R"pb(
                                       polygon { x_m: 0 y_m: 0 }
                                       polygon { x_m: 1 y_m: 0 }
                                       resolution_m: 0.1
                                       reference_frame: REFERENCE_FRAME_WORLD
                                     )pb"),
                                     &map);
  EXPECT_EQ(two_vertices.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(two_vertices.error_message(), HasSubstr("polygon"));

  v1::MapRequest zero_resolution = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  zero_resolution.set_resolution_m(0.0);
  grpc::Status zero = GetMap(zero_resolution, &map);
  EXPECT_EQ(zero.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(zero.error_message(), HasSubstr("resolution_m"));

  grpc::Status both = GetMap(ParseText<v1::MapRequest>(R"pb(
                               polygon { x_m: 0 y_m: 0 }
                               polygon { x_m: 1 y_m: 0 }
                               reference_frame: REFERENCE_FRAME_WORLD
                             )pb"),
                             &map);
  EXPECT_EQ(both.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(both.error_message(), AnyOf(HasSubstr("polygon"), HasSubstr("resolution_m")));

  v1::MapRequest no_frame = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  no_frame.clear_reference_frame();
  grpc::Status unspecified = GetMap(no_frame, &map);
  EXPECT_EQ(unspecified.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(unspecified.error_message(), HasSubstr("reference_frame"));

  EXPECT_EQ(testing::HealthCheck(channel_), "SERVING");
}

TEST_F(TerrainMapServiceTest, FusedPolicyServesAMapAtLeastAsSureAsTheNewest) {
  StreamPlaneFrames(3);
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  v1::ElevationMap newest_map, fused_map;
  ASSERT_TRUE(GetMap(request, &newest_map).ok());
  request.set_policy(v1::MAP_POLICY_FUSED);
  grpc::Status status = GetMap(request, &fused_map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(fused_map.rows(), newest_map.rows());
  EXPECT_EQ(fused_map.cols(), newest_map.cols());
  absl::StatusOr<core::ElevationMap> newest = proto::ElevationMapFromProto(newest_map);
  absl::StatusOr<core::ElevationMap> fused = proto::ElevationMapFromProto(fused_map);
  ASSERT_THAT(newest, IsOk());
  ASSERT_THAT(fused, IsOk());
  EXPECT_EQ(fused->stats.cells_known, newest->stats.cells_known);
  ASSERT_GT(fused->stats.cells_known, 0);
  // Most of a noisy fit's error is ground every frame's window shares
  // (core::solver::kSharedFitShare), which fusing does not average down: a
  // cell whose older frames fit it worse than the newest may come out a
  // little less sure than the newest alone, but nine in ten cells and the
  // map as a whole are surer.
  double fused_variance_sum = 0.0, newest_variance_sum = 0.0;
  int surer = 0;
  for (std::size_t i = 0; i < fused->grid.size(); ++i) {
    if (fused->LabelAt(i) != core::CellLabel::kKnown) continue;
    EXPECT_NEAR(fused->elevation_m[i], 0.0, 0.05) << "cell " << i;
    fused_variance_sum += fused->stddev_m[i] * fused->stddev_m[i];
    newest_variance_sum += newest->stddev_m[i] * newest->stddev_m[i];
    surer += fused->stddev_m[i] <= newest->stddev_m[i];
  }
  EXPECT_LT(fused_variance_sum, newest_variance_sum);
  EXPECT_GE(surer, 9 * fused->stats.cells_known / 10);  // 98 of 100 here
}

TEST_F(TerrainMapServiceTest, BodyCurrentWithAnEmptyStoreIsFailedPrecondition) {
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  v1::ElevationMap map;
  grpc::Status status = GetMap(request, &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("BODY_CURRENT"));
}

TEST_F(TerrainMapServiceTest, BodyCurrentOfAnUnknownSourceIsFailedPrecondition) {
  StreamPlaneFrames(1);
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  request.set_source_id("no-such-scanner");
  v1::ElevationMap map;
  grpc::Status status = GetMap(request, &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("no-such-scanner"));
}

TEST_F(TerrainMapServiceTest, FullMapQueueAnswersResourceExhausted) {
  ServerOptions options = TestOptions();
  options.map_workers = 1;
  options.map_queue_capacity = 1;
  StartServer(options);
  // Occupy the only map thread, then the only queue slot.
  absl::Notification started;
  absl::Notification release;
  ASSERT_TRUE(server_->map_pool().TrySubmit([&] {
    started.Notify();
    release.WaitForNotification();
  }));
  started.WaitForNotification();
  ASSERT_TRUE(server_->map_pool().TrySubmit([] {}));

  v1::ElevationMap map;
  grpc::Status status = GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("queue"));
  // Push back is not failure: health answers, and the request succeeds
  // once the queue drains.
  EXPECT_EQ(testing::HealthCheck(channel_), "SERVING");
  release.Notify();
  while (server_->map_pool().queued() + server_->map_pool().running() > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map).ok());
}

TEST_F(TerrainMapServiceTest, HealthAnswersWhileEveryMapThreadIsBusy) {
  ServerOptions options = TestOptions();
  options.map_workers = 2;
  options.map_queue_capacity = 4;
  StartServer(options);
  // Shared with the tasks: a woken worker may still be inside
  // WaitForNotification when this test body ends.
  const auto release = std::make_shared<absl::Notification>();
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(server_->map_pool().TrySubmit([release] { release->WaitForNotification(); }));
  }
  while (server_->map_pool().running() < 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Map requests queue behind the busy threads...
  std::vector<std::thread> clients;
  std::vector<grpc::Status> statuses(3);
  for (int i = 0; i < 3; ++i) {
    clients.emplace_back([&, i] {
      v1::ElevationMap map;
      statuses[i] = GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map);
    });
  }
  // ...without starving the gRPC threads.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(testing::HealthCheck(channel_), "SERVING");
    EXPECT_EQ(GetStats().maps_built(), 0u);
  }
  release->Notify();
  for (std::thread& client : clients) client.join();
  for (const grpc::Status& status : statuses) EXPECT_TRUE(status.ok()) << status.error_message();
}

// Checks the reply's grid against the grid the request defines, and that the
// label layer, the statistics and the layer sizes agree.
void ExpectConsistentMap(const v1::MapRequest& request, const v1::ElevationMap& map) {
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  absl::StatusOr<core::GridGeometry> grid =
      core::GridCoveringPolygon(parsed->spec.polygon, parsed->spec.resolution_m, 16'000'000);
  ASSERT_THAT(grid, IsOk());
  EXPECT_EQ(map.rows(), static_cast<uint32_t>(grid->rows));
  EXPECT_EQ(map.cols(), static_cast<uint32_t>(grid->cols));
  EXPECT_DOUBLE_EQ(map.resolution_m(), request.resolution_m());
  EXPECT_NEAR(map.origin_m().x_m(), grid->origin_m.x(), 1e-9);
  EXPECT_NEAR(map.origin_m().y_m(), grid->origin_m.y(), 1e-9);
  EXPECT_EQ(map.reference_frame(), request.reference_frame());

  const std::size_t cells = static_cast<std::size_t>(map.rows()) * map.cols();
  ASSERT_EQ(map.label().size(), cells);
  EXPECT_EQ(map.elevation_m().size(), 4 * cells);
  EXPECT_EQ(map.upper_bound_m().size(), 4 * cells);
  EXPECT_EQ(map.stddev_m().size(), 4 * cells);
  uint64_t counts[3] = {0, 0, 0};
  for (char label : map.label()) {
    ASSERT_LT(static_cast<uint8_t>(label), 3);
    ++counts[static_cast<uint8_t>(label)];
  }
  EXPECT_EQ(map.stats().cells_unknown(), counts[0]);
  EXPECT_EQ(map.stats().cells_occluded(), counts[1]);
  EXPECT_EQ(map.stats().cells_known(), counts[2]);
  EXPECT_EQ(counts[0] + counts[1] + counts[2], cells);
}

TEST_F(TerrainMapServiceTest, MapOverFramesHasTheRequestedGridAndConsistentLabels) {
  StreamPlaneFrames(3);
  const v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  v1::ElevationMap map;
  grpc::Status status = GetMap(request, &map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ExpectConsistentMap(request, map);
  EXPECT_EQ(map.stats().images_examined(), 3u);

  // Flat ground at z = 0, in full view: most cells are KNOWN, near zero.
  absl::StatusOr<core::ElevationMap> decoded = proto::ElevationMapFromProto(map);
  ASSERT_THAT(decoded, IsOk());
  EXPECT_GT(decoded->stats.cells_known, static_cast<int64_t>(decoded->grid.size() / 2));
  for (std::size_t i = 0; i < decoded->grid.size(); ++i) {
    if (decoded->LabelAt(i) != core::CellLabel::kKnown) continue;
    EXPECT_NEAR(decoded->elevation_m[i], 0.0, 0.05) << "cell " << i;
  }

  const v1::Stats stats = GetStats();
  EXPECT_EQ(stats.maps_built(), 1u);
  EXPECT_EQ(stats.points_computed(), map.stats().cells_known() + map.stats().cells_occluded());
}

TEST_F(TerrainMapServiceTest, MaxImagesAndSourceIdLimitTheFramesExamined) {
  StreamPlaneFrames(3);
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_max_images(2);
  v1::ElevationMap map;
  ASSERT_TRUE(GetMap(request, &map).ok());
  EXPECT_EQ(map.stats().images_examined(), 2u);

  request.set_max_images(0);
  request.set_source_id("another-scanner");
  ASSERT_TRUE(GetMap(request, &map).ok());
  ExpectConsistentMap(request, map);
  EXPECT_EQ(map.stats().images_examined(), 0u);
  EXPECT_EQ(map.stats().cells_known(), 0u);
}

TEST_F(TerrainMapServiceTest, BodyCurrentMapIsInTheNewestFramesBodyPose) {
  StreamPlaneFrames(3);  // the newest body is at x = 0.3, z = 1
  v1::MapRequest request = ParseText<v1::MapRequest>(R"pb(
    polygon { x_m: 1.7 y_m: -0.5 }
    polygon { x_m: 2.7 y_m: -0.5 }
    polygon { x_m: 2.7 y_m: 0.5 }
    polygon { x_m: 1.7 y_m: 0.5 }
    resolution_m: 0.1
    reference_frame: REFERENCE_FRAME_BODY_CURRENT
  )pb");
  v1::ElevationMap map;
  grpc::Status status = GetMap(request, &map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ExpectConsistentMap(request, map);
  absl::StatusOr<core::Pose3> map_in_world =
      proto::PoseFromProto(map.map_in_world(), "map_in_world");
  ASSERT_THAT(map_in_world, IsOk());
  EXPECT_TRUE(core::PosesAgree(
      *map_in_world, core::PoseFromTranslationRpy(Eigen::Vector3d(0.3, 0.0, 1.0), 0, 0, 0), 1e-9,
      1e-9));
  // The ground is 1 m below the body.
  absl::StatusOr<core::ElevationMap> decoded = proto::ElevationMapFromProto(map);
  ASSERT_THAT(decoded, IsOk());
  ASSERT_GT(decoded->stats.cells_known, 0);
  for (std::size_t i = 0; i < decoded->grid.size(); ++i) {
    if (decoded->LabelAt(i) != core::CellLabel::kKnown) continue;
    EXPECT_NEAR(decoded->elevation_m[i], -1.0, 0.05) << "cell " << i;
  }
}

TEST_F(TerrainMapServiceTest, StoreFailureIsAckedWithItsStatusAndNothingIsStored) {
  class FailingStore final : public storage::FrameStore {
   public:
    absl::StatusOr<storage::PutResult> Put(const core::PreprocessedFrame&) override {
      return absl::UnavailableError("disk: on fire");
    }
    absl::StatusOr<core::PreprocessedFrame> Get(const storage::FrameKey&) const override {
      return absl::NotFoundError("frame");
    }
    absl::StatusOr<std::vector<storage::FrameInfo>> List() const override {
      return std::vector<storage::FrameInfo>{};
    }
    storage::StoreUsage Usage() const override { return {}; }
  };
  absl::StatusOr<std::unique_ptr<LocusServer>> server =
      LocusServer::Start(TestOptions(), std::make_unique<FailingStore>());
  ASSERT_THAT(server, IsOk());
  auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
  testing::StreamResult result = testing::StreamAll(*stub, {MakePlaneFrameProto()});
  ASSERT_THAT(result.acks, SizeIs(1));
  EXPECT_EQ(result.acks[0].status().code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(result.acks[0].status().message(), HasSubstr("on fire"));
  EXPECT_EQ((*server)->image_queue().size(), 0u);
}

// A store whose Put waits until released, to hold frames in flight.
class GatedStore final : public storage::FrameStore {
 public:
  explicit GatedStore(absl::Notification* release)
      : release_(release), inner_(storage::OpenFrameStore("memory").value()) {}
  absl::StatusOr<storage::PutResult> Put(const core::PreprocessedFrame& frame) override {
    release_->WaitForNotification();
    return inner_->Put(frame);
  }
  absl::StatusOr<core::PreprocessedFrame> Get(const storage::FrameKey& key) const override {
    return inner_->Get(key);
  }
  absl::StatusOr<std::vector<storage::FrameInfo>> List() const override { return inner_->List(); }
  storage::StoreUsage Usage() const override { return inner_->Usage(); }

 private:
  absl::Notification* release_;
  std::unique_ptr<storage::FrameStore> inner_;
};

TEST_F(TerrainMapServiceTest, AStreamKeepsOnlyAFewFramesInFlight) {
  absl::Notification release;
  ServerOptions options = TestOptions();
  options.max_frames_in_flight_per_stream = 3;
  absl::StatusOr<std::unique_ptr<LocusServer>> server =
      LocusServer::Start(options, std::make_unique<GatedStore>(&release));
  ASSERT_THAT(server, IsOk());
  auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
  std::vector<v1::Frame> frames;
  for (int i = 1; i <= 10; ++i) {
    frames.push_back(MakePlaneFrameProto(
        PlaneFrameOptions{.frame_id = static_cast<uint64_t>(i), .rows = 16, .cols = 16}));
  }
  testing::StreamResult result;
  std::thread client([&] { result = testing::StreamAll(*stub, frames); });

  WorkerPool& ingest = (*server)->ingest_pool();
  while (ingest.queued() + ingest.running() < 3) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(ingest.queued() + ingest.running(), 3);
  EXPECT_EQ((*server)->image_queue().stats().counters().images_acquired, 3u);

  release.Notify();
  client.join();
  EXPECT_TRUE(result.status.ok());
  ASSERT_THAT(result.acks, SizeIs(10));
  for (const v1::FrameAck& ack : result.acks) EXPECT_EQ(ack.status().code(), 0);
  EXPECT_EQ((*server)->image_queue().size(), 10u);
}

TEST_F(TerrainMapServiceTest, ClientCancellingAStreamLeavesTheServerServing) {
  absl::Notification release;
  absl::StatusOr<std::unique_ptr<LocusServer>> server =
      LocusServer::Start(TestOptions(), std::make_unique<GatedStore>(&release));
  ASSERT_THAT(server, IsOk());
  auto channel = (*server)->InProcessChannel();
  auto stub = v1::TerrainMapService::NewStub(channel);
  {
    grpc::ClientContext context;
    auto stream = stub->StreamFrames(&context);
    for (int i = 1; i <= 3; ++i) {
      ASSERT_TRUE(stream->Write(MakePlaneFrameProto(
          PlaneFrameOptions{.frame_id = static_cast<uint64_t>(i), .rows = 16, .cols = 16})));
    }
    while ((*server)->ingest_pool().running() < 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    context.TryCancel();  // while frames are being stored
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  release.Notify();
  EXPECT_EQ(testing::HealthCheck(channel), "SERVING");
  // The frames that reached the store are stored all the same; a new
  // stream is served normally.
  while ((*server)->ingest_pool().queued() + (*server)->ingest_pool().running() > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  testing::StreamResult result = testing::StreamAll(
      *stub, {MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 9, .rows = 16, .cols = 16})});
  ASSERT_THAT(result.acks, SizeIs(1));
  EXPECT_EQ(result.acks[0].status().code(), 0);
  (*server)->Shutdown();
}

TEST_F(TerrainMapServiceTest, ShutdownFinishesAcceptedWorkRefusesNewWorkThenStops) {
  ServerOptions options = TestOptions();
  options.map_workers = 1;
  StartServer(options);
  // A stream that has delivered one frame and stays open.
  grpc::ClientContext stream_context;
  auto stream = stub_->StreamFrames(&stream_context);
  v1::FrameAck ack;
  ASSERT_TRUE(stream->Write(MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 1})));
  ASSERT_TRUE(stream->Read(&ack));
  EXPECT_EQ(ack.status().code(), 0);
  // A map request accepted and waiting behind a busy map thread.
  absl::Notification started;
  absl::Notification release;
  ASSERT_TRUE(server_->map_pool().TrySubmit([&] {
    started.Notify();
    release.WaitForNotification();
  }));
  started.WaitForNotification();
  grpc::Status accepted_status;
  std::thread accepted([&] {
    v1::ElevationMap map;
    accepted_status = GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map);
  });
  while (server_->map_pool().queued() < 1) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }

  std::thread stopper([&] { server_->Shutdown(absl::Seconds(60)); });
  while (!server_->service().draining()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Draining: health says NOT_SERVING, new work is refused.
  EXPECT_EQ(testing::HealthCheck(channel_), "NOT_SERVING");
  v1::ElevationMap map;
  grpc::Status refused = GetMap(ParseText<v1::MapRequest>(kFrontSquareMapRequest), &map);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(refused.error_message(), HasSubstr("shutting down"));
  ASSERT_TRUE(stream->Write(MakePlaneFrameProto(PlaneFrameOptions{.frame_id = 2})));
  ASSERT_TRUE(stream->Read(&ack));
  EXPECT_EQ(ack.frame_id(), 2u);
  EXPECT_EQ(ack.status().code(), grpc::StatusCode::UNAVAILABLE);

  // The accepted request is answered; then the server stops without waiting
  // for the open stream or the grace period.
  const absl::Time released = absl::Now();
  release.Notify();
  accepted.join();
  EXPECT_TRUE(accepted_status.ok()) << accepted_status.error_message();
  stopper.join();
  EXPECT_LT(absl::Now() - released, absl::Seconds(10));
  EXPECT_FALSE(stream->Read(&ack));
  // The client sees the open stream end as the server going away.
  EXPECT_THAT(stream->Finish().error_code(),
              AnyOf(grpc::StatusCode::UNAVAILABLE, grpc::StatusCode::CANCELLED));
  EXPECT_EQ(server_->image_queue().size(), 1u);
}

TEST_F(TerrainMapServiceTest, ConcurrentStreamsAndMapRequestsAllSucceed) {
  StreamPlaneFrames(1);
  const v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  std::vector<std::thread> threads;
  std::vector<testing::StreamResult> streams(3);
  std::vector<grpc::Status> maps(4);
  for (int s = 0; s < 3; ++s) {
    threads.emplace_back([&, s] {
      std::vector<v1::Frame> frames;
      for (int i = 1; i <= 5; ++i) {
        frames.push_back(MakePlaneFrameProto(PlaneFrameOptions{
            .source_id = "scanner-" + std::to_string(s),
            .frame_id = static_cast<uint64_t>(i),
            .acquired_ns = 2'000'000'000LL + i,
        }));
      }
      streams[s] = testing::StreamAll(*stub_, frames);
    });
  }
  for (int m = 0; m < 4; ++m) {
    threads.emplace_back([&, m] {
      v1::ElevationMap map;
      maps[m] = GetMap(request, &map);
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (const testing::StreamResult& stream : streams) {
    EXPECT_TRUE(stream.status.ok());
    EXPECT_THAT(stream.acks, SizeIs(5));
  }
  for (const grpc::Status& status : maps) EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(server_->image_queue().size(), 16u);
}

TEST_F(TerrainMapServiceTest, RestartedServerWithRocksDbServesTheSameMap) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                                    ("locus_server_restart_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ServerOptions options = TestOptions();
  options.store_spec = "rocksdb:" + dir.string();
  const v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);

  StartServer(options);
  StreamPlaneFrames(3);
  v1::ElevationMap before;
  ASSERT_TRUE(GetMap(request, &before).ok());

  StartServer(options);  // a new process would do the same: reopen the directory
  EXPECT_EQ(server_->image_queue().size(), 3u);
  EXPECT_EQ(GetStats().frames_stored(), 0u);  // nothing new stored by this run
  v1::ElevationMap after;
  ASSERT_TRUE(GetMap(request, &after).ok());
  before.mutable_stats()->clear_compute_ms();
  after.mutable_stats()->clear_compute_ms();
  EXPECT_EQ(before.SerializeAsString(), after.SerializeAsString());

  stub_.reset();
  server_.reset();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace locus::server
