// A foothold map's cost against the frames stored over its ground (issue 12):
// the 25 frames of the foothold walk (foothold_walk.h) stored once, 8 times
// (200) and 80 times (2,000), each time again under new frame ids and later
// acquisition times, as a robot walking the same ground again would store
// them; the newest 25 are always the walk itself, so the newest frames cover
// the region. Each iteration is one foothold map as the server builds it
// (internal::SelectMapJob, then internal::BuildMap on this thread) from an
// Image Queue Manager over a memory store. CPU time is the figure to read;
// the counters say what the map examined and what it found.
//
//   locus_store_size_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "benchmark/benchmark.h"
#include "core/locus_solver.h"
#include "proto/conversions.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/map_budget.h"
#include "storage/frame_store.h"
#include "tests/bench/foothold_walk.h"

namespace locus {
namespace {

// An Image Queue Manager holding `frames` frames: the walk again and again,
// oldest first, 0.5 s apart, the newest now.
server::ImageQueue* QueueOf(int frames) {
  static std::map<int, std::unique_ptr<server::ImageQueue>>* queues =
      new std::map<int, std::unique_ptr<server::ImageQueue>>;
  std::unique_ptr<server::ImageQueue>& queue = (*queues)[frames];
  if (queue != nullptr) return queue.get();
  auto created = server::ImageQueue::Create(storage::OpenFrameStore("memory").value());
  if (!created.ok()) return nullptr;
  queue = *std::move(created);
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  const std::vector<core::RangeFrame>& walk = WalkFrames();
  for (int k = 0; k < frames; ++k) {
    core::RangeFrame frame = walk[k % walk.size()];
    frame.frame_id = static_cast<uint64_t>(k + 1);
    frame.acquired_ns = now_ns - int64_t{500'000'000} * (frames - k);
    if (!queue->Ingest(std::move(frame)).ok()) return nullptr;
  }
  return queue.get();
}

proto::ParsedMapRequest FootholdRequest(v1::MapPolicy policy) {
  v1::MapRequest request;
  for (const Eigen::Vector2d& v : FootholdPolygon().vertices_m) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(v.x());
    p->set_y_m(v.y());
  }
  request.set_resolution_m(0.025);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(policy);
  return proto::MapRequestFromProto(request).value();
}

// Arguments: frames stored, and the policy (0 newest, 1 fused).
void BM_FootholdMapByFramesStored(benchmark::State& state) {
  server::ImageQueue* queue = QueueOf(static_cast<int>(state.range(0)));
  if (queue == nullptr) {
    state.SkipWithError("cannot store the walk's frames");
    return;
  }
  const proto::ParsedMapRequest request =
      FootholdRequest(state.range(1) == 0 ? v1::MAP_POLICY_NEWEST : v1::MAP_POLICY_FUSED);
  core::LocusSolverOptions options;
  options.threads = 1;  // CPU time of this thread is the map's
  core::MapStatistics stats;
  for (auto _ : state) {
    absl::StatusOr<server::internal::MapJob> job =
        server::internal::SelectMapJob(request, *queue, options.band_margin_m, server::MapBudget{});
    if (!job.ok()) {
      state.SkipWithError(std::string(job.status().message()).c_str());
      return;
    }
    absl::StatusOr<server::internal::BuiltMap> built =
        server::internal::BuildMap(*job, *queue, options);
    if (!built.ok()) {
      state.SkipWithError(std::string(built.status().message()).c_str());
      return;
    }
    stats = built->map.stats;
  }
  state.counters["examined"] = stats.images_examined;
  state.counters["skipped"] = stats.images_skipped;
  state.counters["used"] = stats.subimages_used;
  ReportLabels(state, stats);
}
BENCHMARK(BM_FootholdMapByFramesStored)
    ->ArgsProduct({{25, 200, 2000}, {0, 1}})
    ->ArgNames({"stored", "fused"})
    ->Unit(benchmark::kMillisecond);

// The map job's selection alone (the candidates over the region and their
// band; no rectangle, no pixel): the part of the map's cost that still grows
// with the frames stored there.
void BM_FootholdJobSelectionByFramesStored(benchmark::State& state) {
  server::ImageQueue* queue = QueueOf(static_cast<int>(state.range(0)));
  if (queue == nullptr) {
    state.SkipWithError("cannot store the walk's frames");
    return;
  }
  const proto::ParsedMapRequest request = FootholdRequest(v1::MAP_POLICY_NEWEST);
  for (auto _ : state) {
    absl::StatusOr<server::internal::MapJob> job =
        server::internal::SelectMapJob(request, *queue, 0.5, server::MapBudget{});
    benchmark::DoNotOptimize(job);
  }
}
BENCHMARK(BM_FootholdJobSelectionByFramesStored)
    ->Arg(25)
    ->Arg(200)
    ->Arg(2000)
    ->ArgName("stored")
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace locus

BENCHMARK_MAIN();
