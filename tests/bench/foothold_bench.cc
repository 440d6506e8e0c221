// A foothold request — 1 m^2 at 2.5 cm (1,600 cells) — over the 25 frames of
// a simulated obstacle-course walk toward it (foothold_walk.h): GetElevationMap
// over a loopback TCP channel to a real server (the solver alone in-process:
// foothold_solver_bench.cc, which needs no server).

#include <memory>
#include <vector>

#include "benchmark/benchmark.h"
#include "client/terrain_map_client.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/locus_server.h"
#include "tests/bench/foothold_request.h"
#include "tests/bench/foothold_walk.h"

namespace locus {
namespace {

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
  const v1::MapRequest request = FootholdMapRequest();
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
