// PreprocessFrame with every stage on (coating table, corners, low
// reflectance, ambiguity folding, legs, mixed pixels, Canny edges, quads,
// pyramid, bounds) on one 256 x 256 simulated frame with every artefact.
// Target (issue 3): at most 3 ms on one core.

#include <utility>

#include "benchmark/benchmark.h"
#include "core/preprocessed_frame.h"
#include "opencv2/core/utility.hpp"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"

namespace {

void BM_PreprocessFrameAllStages(benchmark::State& state) {
  using namespace locus;
  auto terrain = std::make_shared<const sim::HeightField>(sim::MakeObstacleCourse(7));
  sim::ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = 0.10;
  sim::ArtefactOptions& a = scanner.artefacts;
  a.coating.enabled = a.bottom_corners.enabled = a.dark_patches.enabled = true;
  a.mixed_pixels.enabled = a.legs.enabled = a.wrap.enabled = true;
  sim::WalkOptions walk;
  walk.step_length_m = 4.0;
  sim::SimulatedWalk sim(terrain, walk, scanner, 1);
  sim.NextFrame();
  const core::RangeFrame frame = sim.NextFrame();  // the boulder at x = 5 m in view
  core::PreprocessOptions options;
  options.known_region_defects.coating_correction.offset_m = sim.scanner().CoatingOffsets();
  options.legs.enabled = true;
  cv::setNumThreads(0);  // one core: OpenCV's own threads off
  for (auto _ : state) {
    auto pre = core::PreprocessFrame(frame, options);
    benchmark::DoNotOptimize(pre);
  }
}
BENCHMARK(BM_PreprocessFrameAllStages)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
