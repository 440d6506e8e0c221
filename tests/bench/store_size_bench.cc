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
#include <random>
#include <string>
#include <utility>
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
#include "tests/bench/foothold_request.h"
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
  return proto::MapRequestFromProto(FootholdMapRequest(policy)).value();
}

// One foothold map as the server builds it, on this thread.
// `pass_over`: MapBudget::pass_over_settled (off: every frame with a
// rectangle is read until the map settles, as before the pre-filter).
absl::StatusOr<server::internal::BuiltMap> BuildFoothold(const proto::ParsedMapRequest& request,
                                                         const server::ImageQueue& queue,
                                                         bool pass_over = true) {
  core::LocusSolverOptions options;
  options.threads = 1;  // CPU time of this thread is the map's
  server::MapBudget budget;
  budget.pass_over_settled = pass_over;
  absl::StatusOr<server::internal::MapJob> job =
      server::internal::SelectMapJob(request, queue, options.band_margin_m, budget);
  if (!job.ok()) return job.status();
  return server::internal::BuildMap(*job, queue, options);
}

// Arguments: frames stored, the policy (0 newest, 1 fused), and whether
// the map passes over the frames that can say nothing of its open cells
// (MapBudget::pass_over_settled; 0 is the map job as before it, the same
// map).
void BM_FootholdMapByFramesStored(benchmark::State& state) {
  server::ImageQueue* queue = QueueOf(static_cast<int>(state.range(0)));
  if (queue == nullptr) {
    state.SkipWithError("cannot store the walk's frames");
    return;
  }
  const proto::ParsedMapRequest request =
      FootholdRequest(state.range(1) == 0 ? v1::MAP_POLICY_NEWEST : v1::MAP_POLICY_FUSED);
  core::MapStatistics stats;
  for (auto _ : state) {
    absl::StatusOr<server::internal::BuiltMap> built =
        BuildFoothold(request, *queue, state.range(2) != 0);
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
    ->ArgsProduct({{25, 200, 2000}, {0, 1}, {0, 1}})
    ->ArgNames({"stored", "fused", "pass_over"})
    ->Unit(benchmark::kMillisecond);

// Where locus-load (the soak's load) asks for footholds: the centres of
// the KNOWN cells of a 40 m x 40 m map at 0.25 m around the newest body
// pose, as its DiscoverSeenRegion finds them, over the walk's 25 frames;
// 64 of them drawn with a fixed seed.
const std::vector<Eigen::Vector2d>& SeenFootholdCentres() {
  static const std::vector<Eigen::Vector2d> centres = [] {
    std::vector<Eigen::Vector2d> out;
    server::ImageQueue* queue = QueueOf(kFootholdFrames);
    if (queue == nullptr) return out;
    v1::MapRequest request;
    for (const auto& [x, y] :
         {std::pair{-20.0, -20.0}, {20.0, -20.0}, {20.0, 20.0}, {-20.0, 20.0}}) {
      v1::Point2* p = request.add_polygon();
      p->set_x_m(x);
      p->set_y_m(y);
    }
    request.set_resolution_m(0.25);
    request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
    absl::StatusOr<server::internal::BuiltMap> built =
        BuildFoothold(proto::MapRequestFromProto(request).value(), *queue);
    if (!built.ok()) return out;
    const core::ElevationMap& map = built->map;
    std::vector<Eigen::Vector2d> known;
    for (int r = 0; r < map.grid.rows; ++r) {
      for (int c = 0; c < map.grid.cols; ++c) {
        if (map.label[map.grid.Index(r, c)] != static_cast<uint8_t>(core::CellLabel::kKnown)) {
          continue;
        }
        const Eigen::Vector2d centre = map.grid.CellCenter(r, c);
        known.push_back(
            (map.map_in_world * Eigen::Vector3d(centre.x(), centre.y(), 0.0)).head<2>());
      }
    }
    std::mt19937_64 random(7);
    for (int k = 0; k < 64 && !known.empty(); ++k) {
      out.push_back(known[std::uniform_int_distribution<std::size_t>(0, known.size() - 1)(random)]);
    }
    return out;
  }();
  return centres;
}

proto::ParsedMapRequest FootholdAt(const Eigen::Vector2d& centre, v1::MapPolicy policy) {
  v1::MapRequest request;
  for (const auto& [dx, dy] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(centre.x() + dx);
    p->set_y_m(centre.y() + dy);
  }
  request.set_resolution_m(0.025);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(policy);
  return proto::MapRequestFromProto(request).value();
}

// The soak's maps: foothold maps at the seen region's positions in turn
// (SeenFootholdCentres), many at its edges, where part of the map is ground
// no frame sees and never settles. Each iteration is one map; the counters
// are the means over the positions. Arguments as above.
// (passed_over: frames with a rectangle not read, counted in skipped.)
void BM_SeenFootholdMapsByFramesStored(benchmark::State& state) {
  server::ImageQueue* queue = QueueOf(static_cast<int>(state.range(0)));
  const std::vector<Eigen::Vector2d>& centres = SeenFootholdCentres();
  if (queue == nullptr || centres.empty()) {
    state.SkipWithError("cannot store the walk's frames or find the seen region");
    return;
  }
  const v1::MapPolicy policy = state.range(1) == 0 ? v1::MAP_POLICY_NEWEST : v1::MAP_POLICY_FUSED;
  std::vector<proto::ParsedMapRequest> requests;
  for (const Eigen::Vector2d& centre : centres) requests.push_back(FootholdAt(centre, policy));
  std::size_t next = 0;
  double examined = 0, skipped = 0, passed_over = 0, maps = 0;
  for (auto _ : state) {
    absl::StatusOr<server::internal::BuiltMap> built =
        BuildFoothold(requests[next++ % requests.size()], *queue, state.range(2) != 0);
    if (!built.ok()) {
      state.SkipWithError(std::string(built.status().message()).c_str());
      return;
    }
    examined += built->map.stats.images_examined;
    skipped += built->map.stats.images_skipped;
    passed_over += built->passed_over;
    ++maps;
  }
  state.counters["examined"] = examined / maps;
  state.counters["skipped"] = skipped / maps;
  state.counters["passed_over"] = passed_over / maps;
}
BENCHMARK(BM_SeenFootholdMapsByFramesStored)
    ->ArgsProduct({{25, 200, 2000}, {0, 1}, {0, 1}})
    ->ArgNames({"stored", "fused", "pass_over"})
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
