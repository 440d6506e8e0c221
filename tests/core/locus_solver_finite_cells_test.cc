// Whatever precision a frame declares, down to a noise-free 0, a map never
// serves a number that is not one: every KNOWN cell has a finite elevation
// and a finite stddev > 0, every OCCLUDED cell a finite upper bound. Checked
// over every test scene (plane, slope, obstacle course, rolling field,
// trench), at a declared range stddev of 0 and of 5 cm, under both policies.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/locus_solver.h"
#include "core/polygon.h"
#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AnalyticPlane;
using ::locus::testing::IsOk;
using ::locus::testing::RenderPlaneFrame;

constexpr int kFramesPerScene = 4;

struct Scene {
  std::string name;
  std::vector<RangeFrame> frames;  // acquisition order
  Polygon2 polygon;                // world x-y
};

Scene PlaneScene(std::string name, const AnalyticPlane& plane, double declared_stddev_m) {
  Scene scene{std::move(name), {}, Polygon2{{{2.5, -1.5}, {6.0, -1.5}, {6.0, 1.5}, {2.5, 1.5}}}};
  for (int i = 0; i < kFramesPerScene; ++i) {
    scene.frames.push_back(RenderPlaneFrame(plane, {0.4 * i, 0.1 * i}, 0.05 * i, i + 1,
                                            /*image_side_px=*/0, declared_stddev_m));
  }
  return scene;
}

// A simulated walk with range noise `declared_stddev_m`; the frames declare
// exactly that, 0 included (the simulator itself declares at least its
// quantisation step).
Scene WalkScene(std::string name, std::shared_ptr<const sim::HeightField> terrain,
                Eigen::Vector2d start_xy_m, double declared_stddev_m) {
  sim::WalkOptions walk_options;
  walk_options.start_xy_m = start_xy_m;
  sim::ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = declared_stddev_m;
  sim::SimulatedWalk walk(std::move(terrain), walk_options, scanner, /*seed=*/5);
  const double x0 = start_xy_m.x();
  Scene scene{std::move(name),
              {},
              Polygon2{{{x0 + 1.5, -3.0}, {x0 + 10.0, -3.0}, {x0 + 10.0, 3.0}, {x0 + 1.5, 3.0}}}};
  for (int i = 0; i < kFramesPerScene; ++i) {
    RangeFrame frame = walk.NextFrame();
    frame.conversion.range_stddev_m = declared_stddev_m;
    scene.frames.push_back(std::move(frame));
  }
  return scene;
}

std::shared_ptr<const sim::HeightField> TrenchTerrain() {
  sim::Ditch trench;
  trench.center_x_m = 8.0;
  trench.min_y_m = -5.0;
  trench.max_y_m = 5.0;
  return std::make_shared<const sim::HeightField>(sim::HeightField::FromFunction(
      Eigen::Vector2d(-6.0, -8.0), 0.02, 801, 1001,
      [trench](double x, double y) { return -trench.DepthAt(x, y); }));
}

std::vector<Scene> EveryScene(double declared_stddev_m) {
  std::vector<Scene> scenes;
  scenes.push_back(PlaneScene("plane", AnalyticPlane{}, declared_stddev_m));
  scenes.push_back(
      PlaneScene("slope", AnalyticPlane{0.2, 15.0 * M_PI / 180.0, 0.3}, declared_stddev_m));
  for (const sim::Scenario scenario : {sim::Scenario::kObstacleCourse, sim::Scenario::kField}) {
    scenes.push_back(
        WalkScene(std::string(sim::ScenarioName(scenario)),
                  std::make_shared<const sim::HeightField>(sim::MakeScenarioTerrain(scenario, 3)),
                  Eigen::Vector2d::Zero(), declared_stddev_m));
  }
  scenes.push_back(WalkScene("trench", TrenchTerrain(), {0.0, 0.0}, declared_stddev_m));
  return scenes;
}

class LocusSolverFiniteCells : public ::testing::TestWithParam<double> {};

TEST_P(LocusSolverFiniteCells, KnownAndOccludedCellsCarryFiniteValues) {
  for (const Scene& scene : EveryScene(GetParam())) {
    std::vector<PreprocessedFrame> preprocessed;
    for (const RangeFrame& frame : scene.frames) {
      absl::StatusOr<PreprocessedFrame> p = PreprocessFrame(frame);
      ASSERT_THAT(p, IsOk()) << scene.name;
      preprocessed.push_back(*std::move(p));
    }
    std::vector<const PreprocessedFrame*> newest_first;
    for (auto it = preprocessed.rbegin(); it != preprocessed.rend(); ++it)
      newest_first.push_back(&*it);
    for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
      SCOPED_TRACE(scene.name + (policy == MapPolicy::kNewest ? ", newest" : ", fused"));
      MapSpec spec;
      spec.polygon = scene.polygon;
      spec.resolution_m = 0.05;
      spec.policy = policy;
      const absl::StatusOr<ElevationMap> map = LocusSolver().Solve(spec, newest_first);
      ASSERT_THAT(map, IsOk());
      ASSERT_GT(map->stats.cells_known, 0);
      int64_t bad_known = 0, bad_occluded = 0;
      for (std::size_t i = 0; i < map->grid.size(); ++i) {
        if (map->LabelAt(i) == CellLabel::kKnown) {
          bad_known += !(std::isfinite(map->elevation_m[i]) && std::isfinite(map->stddev_m[i]) &&
                         map->stddev_m[i] > 0.0f);
        } else if (map->LabelAt(i) == CellLabel::kOccluded) {
          bad_occluded += !std::isfinite(map->upper_bound_m[i]);
        }
      }
      EXPECT_EQ(bad_known, 0) << "of " << map->stats.cells_known << " KNOWN cells";
      EXPECT_EQ(bad_occluded, 0) << "of " << map->stats.cells_occluded << " OCCLUDED cells";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(DeclaredRangeStddev, LocusSolverFiniteCells, ::testing::Values(0.0, 0.05),
                         [](const auto& info) { return info.index == 0 ? "Zero" : "FiveCm"; });

}  // namespace
}  // namespace locus::core
