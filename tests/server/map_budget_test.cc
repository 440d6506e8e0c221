// A robot standing still: 2,000 frames of one spot (the same pose, new keys)
// in the store. A foothold map over them examines a bounded few of them,
// newest first, in batches of 8, 16, 32, ... frames, until every cell is
// settled (KNOWN under the newest policy, placed by
// MapBudget::settle_views frames), and is the map of those newest frames;
// without settle_views it examines at most the server's cap of frames. It
// holds at most its frame budget of decoded frames at once, and is the map
// the solver builds from the frames it examined all at once.

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/locus_solver.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "server/frame_cache.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/locus_server.h"
#include "tests/server/image_queue_reads.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using testing::LoadedFrames;
using testing::MakePlaneFrame;
using testing::ParseText;

constexpr int kFrames = 2000;

// 1 m^2 at 2.5 cm (1,600 cells), 2-3 m in front of the robot at the origin.
constexpr char kFootholdRequest[] = R"pb(
  polygon { x_m: 2.0 y_m: -0.5 }
  polygon { x_m: 3.0 y_m: -0.5 }
  polygon { x_m: 3.0 y_m: 0.5 }
  polygon { x_m: 2.0 y_m: 0.5 }
  resolution_m: 0.025
  reference_frame: REFERENCE_FRAME_WORLD
)pb";

// Stores kFrames frames of the one spot, oldest first, 0.1 s apart.
void IngestOneSpot(ImageQueue& image_queue) {
  core::RangeFrame frame = MakePlaneFrame();
  for (int i = 1; i <= kFrames; ++i) {
    frame.frame_id = static_cast<uint64_t>(i);
    frame.acquired_ns = int64_t{100'000'000} * i;
    ASSERT_THAT(image_queue.Ingest(frame), IsOk()) << "frame " << i;
  }
}

// Bit for bit (unset cells hold NaN, which == would call different).
bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// One real server (in-process, in-memory store, a 1 MiB cache so that most
// frames are read back from the store) holding the spot's frames, shared by
// the tests.
class MapBudgetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.cache_bytes = std::size_t{1} << 20;
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = server->release();
    IngestOneSpot(server_->image_queue());
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }

  static const ImageQueue& image_queue() { return server_->image_queue(); }

  static proto::ParsedMapRequest Request(v1::MapPolicy policy) {
    v1::MapRequest request = ParseText<v1::MapRequest>(kFootholdRequest);
    request.set_policy(policy);
    absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
    EXPECT_THAT(parsed, IsOk());
    return *parsed;
  }

  // Ten frames of the spot's size.
  static MapBudget TenFrameBudget() {
    MapBudget budget;
    budget.frame_bytes = 10 * DecodedFrameBytes(MakePlaneFrame().scanner);
    return budget;
  }

  static LocusServer* server_;
};

LocusServer* MapBudgetTest::server_ = nullptr;

TEST_F(MapBudgetTest, AFusedFootholdMapOverTwoThousandFramesOfOneSpotExaminesTheNewestFifteen) {
  auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  v1::MapRequest request = ParseText<v1::MapRequest>(kFootholdRequest);
  request.set_policy(v1::MAP_POLICY_FUSED);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::ElevationMap map;
  const grpc::Status status = stub->GetElevationMap(&context, request, &map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  // The first batch of 8 frames: every cell is placed by the newest 8
  // (MapBudget::settle_views).
  EXPECT_EQ(map.stats().images_examined(), 8u);
  EXPECT_EQ(map.stats().images_skipped(), static_cast<uint32_t>(kFrames - 8));
  EXPECT_GT(map.stats().cells_known(), 1000u);
}

TEST_F(MapBudgetTest, WithoutSettleViewsAFusedMapExaminesTheNewest256) {
  MapBudget budget;
  budget.settle_views = 0;
  absl::StatusOr<internal::MapJob> job =
      internal::SelectMapJob(Request(v1::MAP_POLICY_FUSED), image_queue(), 0.5, budget);
  ASSERT_THAT(job, IsOk());
  EXPECT_EQ(job->candidates.size(), static_cast<std::size_t>(kFrames));
  absl::StatusOr<internal::BuiltMap> built =
      internal::BuildMap(*job, image_queue(), core::LocusSolverOptions{});
  ASSERT_THAT(built, IsOk());
  EXPECT_EQ(built->map.stats.images_examined, 256);
  EXPECT_EQ(built->map.stats.images_skipped, kFrames - 256);
}

TEST_F(MapBudgetTest, AMapOverTwoThousandFramesIsTheMapOfItsNewestFrames) {
  for (const v1::MapPolicy policy : {v1::MAP_POLICY_FUSED, v1::MAP_POLICY_NEWEST}) {
    SCOPED_TRACE(v1::MapPolicy_Name(policy));
    absl::StatusOr<internal::MapJob> job =
        internal::SelectMapJob(Request(policy), image_queue(), 0.5, MapBudget{});
    ASSERT_THAT(job, IsOk());
    absl::StatusOr<internal::BuiltMap> built =
        internal::BuildMap(*job, image_queue(), core::LocusSolverOptions{});
    ASSERT_THAT(built, IsOk());
    // NEWEST: the newest frame labels every cell KNOWN. FUSED: each cell
    // fuses the newest MapBudget::settle_views frames, which all see it.
    const int newest = policy == v1::MAP_POLICY_NEWEST ? 1 : MapBudget{}.settle_views;
    EXPECT_EQ(built->map.stats.images_examined, 8);  // the first batch settles it
    const auto frames = LoadedFrames(image_queue(), "", newest);
    std::vector<const core::PreprocessedFrame*> newest_first;
    for (const auto& frame : frames) newest_first.push_back(frame.get());
    absl::StatusOr<core::ElevationMap> of_newest =
        core::LocusSolver().Solve(job->spec, newest_first);
    ASSERT_THAT(of_newest, IsOk());
    EXPECT_EQ(built->map.label, of_newest->label);
    EXPECT_TRUE(SameBits(built->map.elevation_m, of_newest->elevation_m));
    EXPECT_TRUE(SameBits(built->map.stddev_m, of_newest->stddev_m));
    EXPECT_TRUE(SameBits(built->map.upper_bound_m, of_newest->upper_bound_m));
    EXPECT_EQ(built->map.stats.cells_known, static_cast<int64_t>(built->map.grid.size()));
  }
}

TEST_F(MapBudgetTest, AMapHoldsAtMostItsFrameBudgetAndEqualsTheMapBuiltAllAtOnce) {
  MapBudget budget = TenFrameBudget();
  budget.settle_views = 0;  // every frame up to the cap: the budget decides the batches
  for (const v1::MapPolicy policy : {v1::MAP_POLICY_FUSED, v1::MAP_POLICY_NEWEST}) {
    SCOPED_TRACE(v1::MapPolicy_Name(policy));
    absl::StatusOr<internal::MapJob> job =
        internal::SelectMapJob(Request(policy), image_queue(), 0.5, budget);
    ASSERT_THAT(job, IsOk());
    absl::StatusOr<internal::BuiltMap> built =
        internal::BuildMap(*job, image_queue(), core::LocusSolverOptions{});
    ASSERT_THAT(built, IsOk());
    EXPECT_GT(built->peak_frame_bytes, 0u);
    EXPECT_LE(built->peak_frame_bytes, budget.frame_bytes);
    const core::MapStatistics& stats = built->map.stats;
    EXPECT_EQ(stats.images_examined, static_cast<int>(built->subimages));
    EXPECT_EQ(stats.images_examined + stats.images_skipped, kFrames);
    if (policy == v1::MAP_POLICY_FUSED) {
      // Every frame may still move a fused cell: the cap decides. A batch
      // of 8 frames, then of 10 (the budget): 8 + 24 x 10 + 8.
      EXPECT_EQ(stats.images_examined, 256);
      EXPECT_EQ(built->batches, 26);
    } else {
      // The newest frame labels every cell KNOWN: no older frame than the
      // first batch's can change the map.
      EXPECT_EQ(built->batches, 1);
      EXPECT_EQ(stats.images_examined, 8);
      EXPECT_EQ(stats.cells_known, static_cast<int64_t>(built->map.grid.size()));
    }

    // All at once: the frames the map examined, newest first.
    const auto frames = LoadedFrames(image_queue(), "", stats.images_examined);
    std::vector<const core::PreprocessedFrame*> newest_first;
    for (const auto& frame : frames) newest_first.push_back(frame.get());
    absl::StatusOr<core::ElevationMap> at_once = core::LocusSolver().Solve(job->spec, newest_first);
    ASSERT_THAT(at_once, IsOk());
    EXPECT_EQ(built->map.label, at_once->label);
    EXPECT_TRUE(SameBits(built->map.elevation_m, at_once->elevation_m));
    EXPECT_TRUE(SameBits(built->map.stddev_m, at_once->stddev_m));
    EXPECT_TRUE(SameBits(built->map.upper_bound_m, at_once->upper_bound_m));
    EXPECT_EQ(stats.subimages_used, at_once->stats.subimages_used);
  }
}

TEST_F(MapBudgetTest, ARequestsMaxImagesBelowTheCapStillCaps) {
  proto::ParsedMapRequest request = Request(v1::MAP_POLICY_FUSED);
  request.spec.max_images = 30;
  MapBudget budget = TenFrameBudget();
  budget.settle_views = 0;
  absl::StatusOr<internal::MapJob> job =
      internal::SelectMapJob(request, image_queue(), 0.5, budget);
  ASSERT_THAT(job, IsOk());
  absl::StatusOr<internal::BuiltMap> built =
      internal::BuildMap(*job, image_queue(), core::LocusSolverOptions{});
  ASSERT_THAT(built, IsOk());
  EXPECT_EQ(built->map.stats.images_examined, 30);
  EXPECT_EQ(built->map.stats.images_skipped, kFrames - 30);
  EXPECT_EQ(built->batches, 4);  // 8, 10 (the budget), 10, 2 (the cap)
}

TEST_F(MapBudgetTest, AFrameLargerThanTheBudgetIsLoadedAlone) {
  MapBudget budget;
  budget.frame_bytes = 1;
  budget.max_frames = 4;
  absl::StatusOr<internal::MapJob> job =
      internal::SelectMapJob(Request(v1::MAP_POLICY_FUSED), image_queue(), 0.5, budget);
  ASSERT_THAT(job, IsOk());
  absl::StatusOr<internal::BuiltMap> built =
      internal::BuildMap(*job, image_queue(), core::LocusSolverOptions{});
  ASSERT_THAT(built, IsOk());
  EXPECT_EQ(built->batches, 4);
  EXPECT_EQ(built->peak_frame_bytes, DecodedFrameBytes(MakePlaneFrame().scanner));
  EXPECT_EQ(built->map.stats.images_examined, 4);
}

}  // namespace
}  // namespace locus::server
