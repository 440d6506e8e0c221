// Behind an occluding edge the Locus method must say OCCLUDED, not guess: a
// 0.5 m deep trench across a flat walk hides its near wall and floor from
// the scanner. At range noise from 0 to the paper's 10 cm, the simulator's
// visibility oracle decides which cells no frame sees; at most 1% of them
// may come out KNOWN with an error beyond 3 of their standard deviations,
// and the upper bounds of the OCCLUDED cells must hold, while the flat
// ground the frames see, clear of the lips, stays KNOWN.

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/locus_solver.h"
#include "core/polygon.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/visibility.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;

constexpr double kTrenchCentreXM = 8.0;
// 16 frames 0.5 m apart from x = -4 to 3.5: the trench is seen from 12 m
// down to 4.5 m, and every frame gets its chance to see a lip cell wrongly.
constexpr double kWalkStartXM = -4.0;
constexpr int kFrames = 16;
// Cells farther than this from the trench's centre line lie at least 0.25 m
// from its lips: flat ground, which the frames see plainly.
constexpr double kClearOfTheTrenchM = 0.75;

// Flat ground at z = 0, 2 cm grid, with a trench 1 m wide and 0.5 m deep
// (5 cm wall run) across the walk at x = 8.
std::shared_ptr<const sim::HeightField> TrenchTerrain() {
  sim::Ditch trench;
  trench.center_x_m = kTrenchCentreXM;
  trench.min_y_m = -5.0;
  trench.max_y_m = 5.0;
  return std::make_shared<const sim::HeightField>(sim::HeightField::FromFunction(
      Eigen::Vector2d(-6.0, -8.0), 0.02, 801, 1001,
      [trench](double x, double y) { return -trench.DepthAt(x, y); }));
}

struct OcclusionScore {
  int truly_seen = 0, truly_seen_known = 0;
  int clear_seen = 0, clear_seen_known = 0;  // seen, clear of the trench
  int truly_occluded = 0, truly_occluded_known = 0, false_known = 0;
  int occluded = 0, bounds_valid = 0;
};

class LocusSolverOcclusion : public ::testing::TestWithParam<double> {};

TEST_P(LocusSolverOcclusion, CellsBehindATrenchLipAreOccludedNotFalselyKnown) {
  const double noise_sigma_m = GetParam();
  const std::shared_ptr<const sim::HeightField> terrain = TrenchTerrain();
  sim::ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = noise_sigma_m;
  // The slack on a bound: 3 sigma of the range noise projected to
  // the vertical, 1 cm at noise 0.
  const auto bound_slack_m = [noise_sigma_m](double abs_ray_z) {
    return noise_sigma_m > 0.0 ? 3.0 * noise_sigma_m * abs_ray_z : 0.01;
  };
  OcclusionScore score;
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    for (const uint64_t seed : {1, 2, 3}) {
      sim::WalkOptions walk_options;
      walk_options.start_xy_m = Eigen::Vector2d(kWalkStartXM, 0.0);
      sim::SimulatedWalk walk(terrain, walk_options, scanner, seed);
      auto frames = ::locus::testing::AcquireAndPreprocess(walk, kFrames);
      ASSERT_THAT(frames, IsOk());
      const sim::VisibilityOracle oracle(*terrain, scanner.scanner,
                                         walk.scanner().effective_max_range_m());
      MapSpec spec;
      spec.polygon = Polygon2{{{6.5, -2.0}, {9.5, -2.0}, {9.5, 2.0}, {6.5, 2.0}}};
      spec.resolution_m = 0.05;
      spec.policy = policy;
      auto map = LocusSolver().Solve(spec, frames->newest_first);
      ASSERT_THAT(map, IsOk());
      for (int r = 0; r < map->grid.rows; ++r) {
        for (int c = 0; c < map->grid.cols; ++c) {
          const std::size_t i = map->grid.Index(r, c);
          const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
          const double truth_m = terrain->HeightAt(xy.x(), xy.y());
          bool in_view = false, seen = false;
          double max_abs_ray_z = 0.0;
          for (const auto& frame : frames->frames) {
            const sim::PointVisibility v =
                oracle.Classify(frame->frame.sensor_in_world, xy.x(), xy.y());
            if (v == sim::PointVisibility::kOutOfView) continue;
            in_view = true;
            seen = seen || v == sim::PointVisibility::kVisible;
            const Eigen::Vector3d ray = Eigen::Vector3d(xy.x(), xy.y(), truth_m) -
                                        frame->frame.sensor_in_world.translation();
            max_abs_ray_z = std::max(max_abs_ray_z, std::abs(ray.z()) / ray.norm());
          }
          const CellLabel label = map->LabelAt(i);
          if (seen) {
            ++score.truly_seen;
            score.truly_seen_known += label == CellLabel::kKnown;
            if (std::abs(xy.x() - kTrenchCentreXM) > kClearOfTheTrenchM) {
              ++score.clear_seen;
              score.clear_seen_known += label == CellLabel::kKnown;
            }
          } else if (in_view) {
            ++score.truly_occluded;
            if (label == CellLabel::kKnown) {
              ++score.truly_occluded_known;
              score.false_known += std::abs(map->elevation_m[i] - truth_m) > 3.0 * map->stddev_m[i];
            }
          }
          if (label == CellLabel::kOccluded) {
            ++score.occluded;
            score.bounds_valid += truth_m <= map->upper_bound_m[i] + bound_slack_m(max_abs_ray_z);
          }
        }
      }
    }
  }
  std::printf(
      "trench at %.0f cm noise: %d of %d truly occluded cells falsely KNOWN (%d KNOWN); "
      "%d of %d truly seen KNOWN (%d of %d clear of the trench); %d of %d upper bounds "
      "hold\n",
      100.0 * noise_sigma_m, score.false_known, score.truly_occluded, score.truly_occluded_known,
      score.truly_seen_known, score.truly_seen, score.clear_seen_known, score.clear_seen,
      score.bounds_valid, score.occluded);
  // The trench must hide enough ground to judge by.
  ASSERT_GT(score.truly_occluded, 2000);
  EXPECT_LE(score.false_known, 0.01 * score.truly_occluded);
  EXPECT_GE(score.bounds_valid, 0.99 * score.occluded);
  // Seen ground within a few noise sigmas of a lip is ambiguous (the line
  // emerges from the edge's gap just above it, as it does just behind the
  // lip); clear of the trench it must be KNOWN.
  EXPECT_GE(score.clear_seen_known, 0.99 * score.clear_seen);
}

INSTANTIATE_TEST_SUITE_P(RangeNoise, LocusSolverOcclusion, ::testing::Values(0.0, 0.02, 0.05, 0.10),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "noise_" + std::to_string(static_cast<int>(100.0 * info.param)) +
                                  "cm";
                         });

}  // namespace
}  // namespace locus::core
