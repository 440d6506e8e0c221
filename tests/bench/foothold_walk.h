#ifndef LOCUS_TESTS_BENCH_FOOTHOLD_WALK_H_
#define LOCUS_TESTS_BENCH_FOOTHOLD_WALK_H_

// The foothold benchmarks' walk and request: the 25 frames of a simulated
// obstacle-course walk (issue 4: up to 25 candidate subimages) and 1 m^2
// 3 m ahead of the newest pose (foothold_bench, foothold_solver_bench).

#include <vector>

#include "benchmark/benchmark.h"
#include "core/elevation_map.h"
#include "core/polygon.h"
#include "core/range_frame.h"
#include "sensor_bridge/sim/walk.h"

namespace locus {

inline constexpr int kFootholdFrames = 25;

inline const std::vector<core::RangeFrame>& WalkFrames() {
  static const std::vector<core::RangeFrame> frames = [] {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 5);
    std::vector<core::RangeFrame> out;
    for (int i = 0; i < kFootholdFrames; ++i) out.push_back(walk.NextFrame());
    return out;
  }();
  return frames;
}

// 1 m x 1 m, 3 m ahead of the newest body pose, which faces +x.
inline core::Polygon2 FootholdPolygon() {
  const Eigen::Vector3d body = WalkFrames().back().robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5;
  return core::Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}};
}

// The map's labels as the benchmark's counters.
inline void ReportLabels(benchmark::State& state, const core::MapStatistics& stats) {
  state.counters["cells_known"] = static_cast<double>(stats.cells_known);
  state.counters["cells_occluded"] = static_cast<double>(stats.cells_occluded);
  state.counters["cells_unknown"] = static_cast<double>(stats.cells_unknown);
}

}  // namespace locus

#endif  // LOCUS_TESTS_BENCH_FOOTHOLD_WALK_H_
