// The simulator's cost per frame: one 256 x 256 frame of the 2 cm obstacle
// course ray-cast with 10 cm range noise (the whole NextFrame, one core).
// Was a timed unit test; timing belongs in a benchmark on a shared machine.

#include "benchmark/benchmark.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::sim {
namespace {

void BM_SimulateObstacleCourseFrame(benchmark::State& state) {
  SimulatedWalk walk = MakeScenarioWalk(Scenario::kObstacleCourse, 0.1, 1);
  for (auto _ : state) {
    const core::RangeFrame frame = walk.NextFrame();
    benchmark::DoNotOptimize(frame.range_counts.data());
  }
}
BENCHMARK(BM_SimulateObstacleCourseFrame)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace locus::sim

BENCHMARK_MAIN();
