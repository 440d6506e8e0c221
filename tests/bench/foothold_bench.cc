// A foothold request — 1 m^2 at 2.5 cm (1,600 cells) — over the 25 frames of
// a simulated obstacle-course walk toward it (issue 4: up to 25 candidate
// subimages): the solver in-process, and GetElevationMap over a loopback TCP
// channel to a real server.

#include <memory>
#include <vector>

#include "benchmark/benchmark.h"
#include "client/terrain_map_client.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/locus_server.h"

namespace locus {
namespace {

constexpr int kFrames = 25;

const std::vector<core::RangeFrame>& WalkFrames() {
  static const std::vector<core::RangeFrame> frames = [] {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 5);
    std::vector<core::RangeFrame> out;
    for (int i = 0; i < kFrames; ++i) out.push_back(walk.NextFrame());
    return out;
  }();
  return frames;
}

// 1 m x 1 m, 3 m ahead of the newest body pose, which faces +x.
core::Polygon2 FootholdPolygon() {
  const Eigen::Vector3d body = WalkFrames().back().robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5;
  return core::Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}};
}

void ReportLabels(benchmark::State& state, const core::MapStatistics& stats) {
  state.counters["cells_known"] = static_cast<double>(stats.cells_known);
  state.counters["cells_occluded"] = static_cast<double>(stats.cells_occluded);
  state.counters["cells_unknown"] = static_cast<double>(stats.cells_unknown);
}

void BM_SolverFoothold(benchmark::State& state) {
  std::vector<core::PreprocessedFrame> frames;
  for (const core::RangeFrame& frame : WalkFrames()) frames.push_back(*core::PreprocessFrame(frame));
  std::vector<const core::PreprocessedFrame*> newest_first;
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) newest_first.push_back(&*it);
  core::MapSpec spec;
  spec.polygon = FootholdPolygon();
  spec.resolution_m = 0.025;
  const core::LocusSolver solver;
  core::MapStatistics stats;
  for (auto _ : state) {
    auto map = solver.Solve(spec, newest_first);
    if (!map.ok()) {
      state.SkipWithError(std::string(map.status().message()).c_str());
      return;
    }
    stats = map->stats;
    benchmark::DoNotOptimize(map->elevation_m.data());
  }
  ReportLabels(state, stats);
}
BENCHMARK(BM_SolverFoothold)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_GetElevationMapLoopback(benchmark::State& state) {
  server::ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  auto server = server::LocusServer::Start(options);
  if (!server.ok()) {
    state.SkipWithError(std::string(server.status().message()).c_str());
    return;
  }
  for (const core::RangeFrame& frame : WalkFrames()) {
    if (auto stored = (*server)->image_queue().Ingest(frame); !stored.ok()) {
      state.SkipWithError(std::string(stored.status().message()).c_str());
      return;
    }
  }
  auto client = client::TerrainMapClient::Connect((*server)->address());
  if (!client.ok() || !(*client)->WaitForReady(absl::Seconds(10)).ok()) {
    state.SkipWithError("cannot connect to the loopback server");
    return;
  }
  v1::MapRequest request;
  for (const Eigen::Vector2d& v : FootholdPolygon().vertices_m) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(v.x());
    p->set_y_m(v.y());
  }
  request.set_resolution_m(0.025);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  core::MapStatistics stats;
  for (auto _ : state) {
    auto reply = (*client)->GetElevationMap(request, absl::Seconds(10));
    if (!reply.ok()) {
      state.SkipWithError(std::string(reply.status().message()).c_str());
      return;
    }
    stats = reply->map.stats;
  }
  ReportLabels(state, stats);
}
BENCHMARK(BM_GetElevationMapLoopback)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace locus

BENCHMARK_MAIN();
