// libFuzzer target: bytes as a locus.v1.MapRequest, through what
// GetElevationMap does with it, less gRPC: proto::MapRequestFromProto
// (validation) -> CheckMapFitsReply -> SelectMapJob (the subimage query) ->
// BuildMap (the Locus solver, batch by batch) -> ElevationMapToProto; and,
// as a watch would, MapWouldUseFrame for every stored frame. The scene is
// fixed: four simulator frames of an obstacle-course walk in an in-memory
// store, built once. A map served must decode on the client's side.
//
// The one departure from the server: maps are capped at kFuzzMaxCells cells
// (the server's cap is 16 M) so that an input costs milliseconds; the cap is
// enforced by the same check, so its path is fuzzed all the same.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "google/protobuf/stubs/logging.h"
#include "locus/v1/elevation_map.pb.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/internal/map_reply_limit.h"
#include "server/terrain_map_service.h"
#include "storage/memory_frame_store.h"

namespace {

constexpr int64_t kFuzzMaxCells = 16'384;
constexpr int kSceneFrames = 4;

using locus::server::ImageQueue;
namespace internal = locus::server::internal;

[[noreturn]] void Fail(const char* what, const absl::Status& status) {
  std::fprintf(stderr, "%s: %s\n", what, status.ToString().c_str());
  std::abort();
}

struct Scene {
  std::unique_ptr<ImageQueue> queue;
  std::vector<locus::storage::FrameKey> keys;
  locus::server::TerrainMapServiceOptions options;
};

const Scene& TheScene() {
  static const Scene* const scene = [] {
    auto* built = new Scene;
    absl::StatusOr<std::unique_ptr<ImageQueue>> queue =
        ImageQueue::Create(locus::storage::NewMemoryFrameStore());
    if (!queue.ok()) Fail("ImageQueue::Create", queue.status());
    built->queue = *std::move(queue);
    locus::sim::SimulatedWalk walk = locus::sim::MakeScenarioWalk(
        locus::sim::Scenario::kObstacleCourse, /*noise_sigma_m=*/0.02, /*seed=*/1);
    for (int i = 0; i < kSceneFrames; ++i) {
      locus::core::RangeFrame frame = walk.NextFrame();
      built->keys.push_back({frame.source_id, frame.frame_id});
      absl::StatusOr<bool> stored = built->queue->Ingest(std::move(frame));
      if (!stored.ok()) Fail("ingesting the scene", stored.status());
    }
    built->options.solver.max_cells = kFuzzMaxCells;
    return built;
  }();
  return *scene;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // Protobuf logs every string field that is not UTF-8: noise.
  google::protobuf::SetLogHandler(nullptr);
  TheScene();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const Scene& scene = TheScene();
  locus::v1::MapRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  absl::StatusOr<locus::proto::ParsedMapRequest> parsed =
      locus::proto::MapRequestFromProto(request);
  if (!parsed.ok()) return 0;
  const locus::server::TerrainMapServiceOptions& options = scene.options;
  if (!internal::CheckMapFitsReply(parsed->spec, options.solver.max_cells, options.max_reply_bytes)
           .ok()) {
    return 0;
  }
  for (const locus::storage::FrameKey& key : scene.keys) {
    internal::MapWouldUseFrame(*parsed, *scene.queue, key, options.solver.band_margin_m,
                               options.map_budget.max_frames);
  }
  absl::StatusOr<internal::MapJob> job = internal::SelectMapJob(
      *parsed, *scene.queue, options.solver.band_margin_m, options.map_budget);
  if (!job.ok()) return 0;
  absl::StatusOr<internal::BuiltMap> built = internal::BuildMap(*job, *scene.queue, options.solver);
  if (!built.ok()) return 0;

  locus::v1::ElevationMap reply;
  locus::proto::ElevationMapToProto(built->map, job->reference_frame, &reply);
  absl::StatusOr<locus::core::ElevationMap> decoded = locus::proto::ElevationMapFromProto(reply);
  if (!decoded.ok()) Fail("a served map does not decode", decoded.status());
  if (reply.ByteSizeLong() > static_cast<std::size_t>(options.max_reply_bytes)) {
    Fail("a served map is larger than the reply limit", absl::OkStatus());
  }
  return 0;
}
