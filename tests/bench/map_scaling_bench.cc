// A map's server compute time against its size and against the frames that
// see it (issue 12, docs/PERFORMANCE.md): each iteration is one map as the
// server builds it (internal::SelectMapJob, then internal::BuildMap on this
// thread, one solver thread) from an Image Queue Manager over a memory
// store, so the figure is the map worker's CPU for the map. Two families:
//
// * cells: a square WORLD map at 2.5 cm centred on the foothold map's centre
//   (foothold_walk.h: 3 m ahead of the newest of 25 frames of an
//   obstacle-course walk), 100 to 1,000,000 cells; the larger squares reach
//   ground no frame sees (UNKNOWN, cheap): the counters say how much.
// * frames seen: a robot standing still at the origin (each frame a fresh
//   draw of 2 cm range noise), 1 to 100 frames, the 1 m^2 foothold 2.5 m
//   ahead, which every frame sees; with the server's settling (MapBudget's
//   settle_views 8) and without it (every frame read: the solver's own
//   growth with the frames).
//
// CPU time is the figure to read (the machine is shared):
//   locus_map_scaling_bench --benchmark_repetitions=3 --benchmark_filter=Cells

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "benchmark/benchmark.h"
#include "core/locus_solver.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/map_budget.h"
#include "storage/frame_store.h"
#include "tests/bench/foothold_walk.h"

namespace locus {
namespace {

constexpr double kResolutionM = 0.025;
constexpr int kMaxFramesSeen = 100;

// An Image Queue Manager over a memory store holding `frames`, re-timed so
// that the last is acquired now and each 0.5 s after the one before.
std::unique_ptr<server::ImageQueue> QueueHolding(std::vector<core::RangeFrame> frames) {
  auto created = server::ImageQueue::Create(storage::OpenFrameStore("memory").value());
  if (!created.ok()) return nullptr;
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  const int64_t count = static_cast<int64_t>(frames.size());
  for (int64_t k = 0; k < count; ++k) {
    core::RangeFrame& frame = frames[static_cast<std::size_t>(k)];
    frame.frame_id = static_cast<uint64_t>(k + 1);
    frame.acquired_ns = now_ns - int64_t{500'000'000} * (count - k);
    if (!(*created)->Ingest(std::move(frame)).ok()) return nullptr;
  }
  return *std::move(created);
}

// The 100 frames of a robot standing still at the origin, facing +x.
const std::vector<core::RangeFrame>& StandingFrames() {
  static const std::vector<core::RangeFrame> frames = [] {
    sim::WalkOptions still;
    still.step_length_m = 0.0;
    sim::ScannerSimOptions scanner;
    scanner.range_noise_sigma_m = 0.02;
    sim::SimulatedWalk walk(std::make_shared<const sim::HeightField>(
                                sim::MakeScenarioTerrain(sim::Scenario::kObstacleCourse, 5)),
                            still, scanner, 5);
    std::vector<core::RangeFrame> out;
    for (int i = 0; i < kMaxFramesSeen; ++i) out.push_back(walk.NextFrame());
    return out;
  }();
  return frames;
}

// The queues, built once each: the foothold walk (key 0) and the newest
// `n` standing frames (key n).
server::ImageQueue* Queue(int key) {
  static auto* queues = new std::map<int, std::unique_ptr<server::ImageQueue>>;
  std::unique_ptr<server::ImageQueue>& queue = (*queues)[key];
  if (queue != nullptr) return queue.get();
  if (key == 0) {
    queue = QueueHolding(WalkFrames());
  } else {
    const std::vector<core::RangeFrame>& all = StandingFrames();
    queue = QueueHolding(std::vector<core::RangeFrame>(all.end() - key, all.end()));
  }
  return queue.get();
}

// A WORLD map of the square of side `side_m` centred on `centre`.
proto::ParsedMapRequest SquareRequest(const Eigen::Vector2d& centre, double side_m, bool fused) {
  v1::MapRequest request;
  const double h = side_m / 2;
  for (const auto& [dx, dy] : {std::pair{-h, -h}, {h, -h}, {h, h}, {-h, h}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(centre.x() + dx);
    p->set_y_m(centre.y() + dy);
  }
  request.set_resolution_m(kResolutionM);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(fused ? v1::MAP_POLICY_FUSED : v1::MAP_POLICY_NEWEST);
  return proto::MapRequestFromProto(request).value();
}

// One map as a map worker builds it; `settle_views` as MapBudget's.
absl::StatusOr<server::internal::BuiltMap> BuildOnThisThread(const proto::ParsedMapRequest& request,
                                                             const server::ImageQueue& queue,
                                                             int settle_views) {
  core::LocusSolverOptions options;
  options.threads = 1;
  server::MapBudget budget;
  budget.settle_views = settle_views;
  absl::StatusOr<server::internal::MapJob> job =
      server::internal::SelectMapJob(request, queue, options.band_margin_m, budget);
  if (!job.ok()) return job.status();
  return server::internal::BuildMap(*job, queue, options);
}

// Times the map and reports what it held and used.
void RunMaps(benchmark::State& state, const proto::ParsedMapRequest& request,
             server::ImageQueue* queue, int settle_views) {
  if (queue == nullptr) {
    state.SkipWithError("cannot store the frames");
    return;
  }
  core::MapStatistics stats;
  for (auto _ : state) {
    absl::StatusOr<server::internal::BuiltMap> built =
        BuildOnThisThread(request, *queue, settle_views);
    if (!built.ok()) {
      state.SkipWithError(std::string(built.status().message()).c_str());
      return;
    }
    stats = built->map.stats;
  }
  state.counters["cells"] =
      static_cast<double>(stats.cells_known + stats.cells_occluded + stats.cells_unknown);
  state.counters["examined"] = stats.images_examined;
  state.counters["used"] = stats.subimages_used;
  ReportLabels(state, stats);
}

// Arguments: cells asked for (the square's side is sqrt(cells) x 2.5 cm),
// the policy (0 newest, 1 fused).
void BM_MapByCells(benchmark::State& state) {
  const double side_m = std::sqrt(static_cast<double>(state.range(0))) * kResolutionM;
  const core::Polygon2 foothold = FootholdPolygon();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& v : foothold.vertices_m) centre += v / 4.0;
  RunMaps(state, SquareRequest(centre, side_m, state.range(1) != 0), Queue(0),
          server::MapBudget{}.settle_views);
}
BENCHMARK(BM_MapByCells)
    ->ArgsProduct({{100, 1'000, 10'000, 100'000, 1'000'000}, {0, 1}})
    ->ArgNames({"cells", "fused"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// Arguments: frames stored (all see the map), the policy (0 newest, 1
// fused), settle_views (8: the server's; 0: every frame).
void BM_MapByFramesSeen(benchmark::State& state) {
  RunMaps(state, SquareRequest(Eigen::Vector2d(3.0, 0.0), 1.0, state.range(1) != 0),
          Queue(static_cast<int>(state.range(0))), static_cast<int>(state.range(2)));
}
BENCHMARK(BM_MapByFramesSeen)
    ->ArgsProduct({{1, 2, 5, 10, 25, 50, 100}, {0, 1}, {8, 0}})
    ->ArgNames({"seen", "fused", "settle"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace locus

BENCHMARK_MAIN();
