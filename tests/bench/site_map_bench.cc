// A composite site map like the paper's Figure 5 (issue 4, Speed): 20 m x
// 20 m at 5 cm (160,000 cells) of the obstacle course from every frame of a
// 100 m simulated walk, by the Locus method with the map work spread over
// threads, and on the same frames by the method a user would otherwise
// pick, the elevation_mapping-style Kalman height map
// (core/baseline/height_map_fusion). Each is scored once against the
// simulator's truth (tests/eval: RMS of KNOWN cells away from jumps,
// coverage of truly seen cells, false KNOWN in truly occluded cells), shown
// as counters and printed side by side at the end.
//
// The walk: 5 parallel passes of 20 m, 4 m apart (y = -8 ... 8), each
// heading +x from x = 0 over the site x in [5, 25], y in [-10, 10], a frame
// every metre (100 frames, 100 m scanned; the robot walks back between
// passes without scanning, so the boulders leave shadows no frame sees and
// false KNOWN can be scored), range noise 10 cm (the paper's precision).
// Generating and scoring it takes a while, once, before the first benchmark.
// Locus runs with the solver's default, every frame for every cell, and as
// the server runs it, a cell settled once 8 frames said something of it
// (LocusSolverOptions::settle_views; server/map_budget.h): "settle 8".

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/baseline/height_map_fusion.h"
#include "core/grid_geometry.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/visibility.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/eval/ltm_evaluation.h"

namespace locus {
namespace {

constexpr double kNoiseSigmaM = 0.10;
constexpr double kResolutionM = 0.05;
constexpr double kJumpM = 0.10;  // cells next to larger jumps are left out of the RMS
constexpr int kPasses = 5;
constexpr int kFramesPerPass = 20;  // one a metre
constexpr double kPassSpacingM = 4.0;
constexpr uint64_t kSeed = 11;

const core::Polygon2& SitePolygon() {
  static const core::Polygon2 polygon{{{5.0, -10.0}, {25.0, -10.0}, {25.0, 10.0}, {5.0, 10.0}}};
  return polygon;
}

// The walk's frames, preprocessed, and the truth of the site's grid.
struct Site {
  std::vector<std::unique_ptr<core::PreprocessedFrame>> frames;  // acquisition order
  std::vector<const core::PreprocessedFrame*> newest_first;
  eval::RequestTruth truth;
};

const Site& TheSite() {
  static const Site* site = [] {
    auto* out = new Site;
    auto terrain = std::make_shared<const sim::HeightField>(sim::MakeObstacleCourse(kSeed));
    sim::ScannerSimOptions scanner;
    scanner.range_noise_sigma_m = kNoiseSigmaM;
    double max_range_m = 0.0;
    for (int pass = 0; pass < kPasses; ++pass) {
      sim::WalkOptions walk_options;
      walk_options.step_length_m = 1.0;
      walk_options.start_xy_m = Eigen::Vector2d(0.0, (pass - kPasses / 2) * kPassSpacingM);
      walk_options.start_time_ns =
          sim::kDefaultWalkEpochNs + pass * kFramesPerPass * walk_options.step_period_ns;
      sim::SimulatedWalk walk(terrain, walk_options, scanner, kSeed + pass,
                              "site-pass-" + std::to_string(pass));
      max_range_m = walk.scanner().effective_max_range_m();
      for (int i = 0; i < kFramesPerPass; ++i) {
        absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(walk.NextFrame());
        if (!frame.ok()) {
          std::fprintf(stderr, "preprocessing failed: %s\n", frame.status().ToString().c_str());
          std::abort();
        }
        out->frames.push_back(std::make_unique<core::PreprocessedFrame>(*std::move(frame)));
      }
    }
    std::vector<eval::FrameTruth> frame_truth;
    for (auto it = out->frames.rbegin(); it != out->frames.rend(); ++it) {
      out->newest_first.push_back(it->get());
      frame_truth.push_back({(*it)->frame.sensor_in_world, (*it)->frame.sensor_in_world.inverse()});
    }
    const core::GridGeometry grid =
        *core::GridCoveringPolygon(SitePolygon(), kResolutionM, 16'000'000);
    const sim::VisibilityOracle oracle(*terrain, scanner.scanner, max_range_m);
    out->truth =
        eval::ComputeRequestTruth(grid, SitePolygon(), oracle, frame_truth, max_range_m, kJumpM, 2);
    return out;
  }();
  return *site;
}

struct MethodResult {
  eval::Metrics metrics;
  double median_ms = 0.0;  // filled from the runs below
};
std::map<std::string, MethodResult>& Results() {
  static std::map<std::string, MethodResult> results;
  return results;
}

core::MapSpec SiteSpec(core::MapPolicy policy) {
  core::MapSpec spec;
  spec.polygon = SitePolygon();
  spec.resolution_m = kResolutionM;
  spec.policy = policy;
  return spec;
}

// "locus-fused (2 threads)", "... settle 8" when frames settle.
std::string MethodName(const std::string& name, int64_t threads, int64_t settle_views) {
  std::string out = name + " (" + std::to_string(threads) + " threads";
  if (settle_views > 0) out += ", settle " + std::to_string(settle_views);
  return out + ")";
}

void Report(benchmark::State& state, const std::string& name, const core::ElevationMap& map) {
  eval::Metrics metrics;
  eval::ScoreMap(map, TheSite().truth, kNoiseSigmaM, metrics);
  Results()[name].metrics = metrics;
  state.counters["frames"] = static_cast<double>(TheSite().newest_first.size());
  state.counters["cells"] = static_cast<double>(map.grid.size());
  state.counters["rms_cm"] = 100.0 * metrics.RmsM();
  state.counters["coverage_pct"] = 100.0 * metrics.Coverage();
  state.counters["false_known_pct"] = 100.0 * metrics.FalseKnownShare();
  state.counters["occluded_cells"] = static_cast<double>(map.stats.cells_occluded);
}

// Args: threads, and settle_views (0: the solver's default, every frame;
// 8: the server's, server/map_budget.h).
void BM_SiteMapLocus(benchmark::State& state, core::MapPolicy policy, const std::string& name) {
  const Site& site = TheSite();
  core::LocusSolverOptions options;
  options.threads = static_cast<int>(state.range(0));
  options.settle_views = static_cast<int>(state.range(1));
  const core::LocusSolver solver(options);
  const core::MapSpec spec = SiteSpec(policy);
  absl::StatusOr<core::ElevationMap> map;
  for (auto _ : state) {
    map = solver.Solve(spec, site.newest_first);
    if (!map.ok()) {
      state.SkipWithError(std::string(map.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(map->elevation_m.data());
  }
  Report(state, MethodName(name, state.range(0), state.range(1)), *map);
}

void BM_SiteMapKalmanBaseline(benchmark::State& state) {
  const Site& site = TheSite();
  const core::MapSpec spec = SiteSpec(core::MapPolicy::kNewest);
  absl::StatusOr<core::ElevationMap> map;
  for (auto _ : state) {
    map = baseline::FuseHeightMap(spec, site.newest_first);
    if (!map.ok()) {
      state.SkipWithError(std::string(map.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(map->elevation_m.data());
  }
  Report(state, "kalman-baseline (1 thread)", *map);
}

BENCHMARK_CAPTURE(BM_SiteMapLocus, newest, core::MapPolicy::kNewest, "locus-newest")
    ->Args({2, 0})
    ->Args({1, 0})
    ->Args({2, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_SiteMapLocus, fused, core::MapPolicy::kFused, "locus-fused")
    ->Args({2, 0})
    ->Args({2, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_SiteMapKalmanBaseline)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// Keeps the median real time of each method for the closing table.
class TableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      const std::string label = MethodLabel(run.benchmark_name());
      if (!label.empty()) Results()[label].median_ms = run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  static std::string MethodLabel(const std::string& benchmark) {
    if (benchmark.find("KalmanBaseline") != std::string::npos) return "kalman-baseline (1 thread)";
    const std::string name =
        benchmark.find("/fused/") != std::string::npos ? "locus-fused" : "locus-newest";
    // BM_SiteMapLocus/<policy>/<threads>/<settle_views>/...
    const std::size_t threads_at = benchmark.find('/', benchmark.find('/') + 1);
    if (threads_at == std::string::npos) return "";
    const std::size_t settle_at = benchmark.find('/', threads_at + 1);
    if (settle_at == std::string::npos) return "";
    const std::string threads = benchmark.substr(threads_at + 1, settle_at - threads_at - 1);
    const std::string settle =
        benchmark.substr(settle_at + 1, benchmark.find('/', settle_at + 1) - settle_at - 1);
    return MethodName(name, std::stoll(threads), std::stoll(settle));
  }
};

void PrintTable() {
  const Site& site = TheSite();
  int64_t seen = 0, occluded = 0;
  for (std::size_t i = 0; i < site.truth.grid.size(); ++i) {
    if (!site.truth.inside[i]) continue;
    seen += site.truth.seen[i];
    occluded += !site.truth.seen[i] && site.truth.in_view[i];
  }
  std::printf(
      "\nSite map 20 m x 20 m at 5 cm (%zu cells) from %zu frames, noise %.0f cm; truth: %lld "
      "cells truly seen, %lld truly occluded\n",
      site.truth.grid.size(), site.newest_first.size(), 100.0 * kNoiseSigmaM,
      static_cast<long long>(seen), static_cast<long long>(occluded));
  std::printf("%-36s %12s %9s %10s %13s %10s\n", "method", "median ms", "RMS cm", "coverage",
              "false KNOWN", "OCCLUDED");
  for (const auto& [name, result] : Results()) {
    const eval::Metrics& m = result.metrics;
    std::printf("%-36s %12.1f %9.2f %9.2f%% %12.2f%% %10lld\n", name.c_str(), result.median_ms,
                100.0 * m.RmsM(), 100.0 * m.Coverage(), 100.0 * m.FalseKnownShare(),
                static_cast<long long>(m.occluded));
  }
}

}  // namespace
}  // namespace locus

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  locus::TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  locus::PrintTable();
  benchmark::Shutdown();
  return 0;
}
