// The foothold solver in-process: 1 m^2 at 2.5 cm (1,600 cells) over the 25
// frames of foothold_walk.h's walk, newest policy, one thread (issue 12's
// speed target: at most 0.45 ms median). Core and simulator only, so it
// builds without the server.

#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "tests/bench/foothold_walk.h"

namespace locus {
namespace {

void BM_SolverFoothold(benchmark::State& state) {
  std::vector<core::PreprocessedFrame> frames;
  for (const core::RangeFrame& frame : WalkFrames())
    frames.push_back(*core::PreprocessFrame(frame));
  std::vector<const core::PreprocessedFrame*> newest_first;
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) newest_first.push_back(&*it);
  core::MapSpec spec;
  spec.polygon = FootholdPolygon();
  spec.resolution_m = 0.025;
  core::LocusSolverOptions options;
  options.threads = 1;
  const core::LocusSolver solver(options);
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
BENCHMARK(BM_SolverFoothold)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace locus

BENCHMARK_MAIN();
