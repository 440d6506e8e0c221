// On the simulated obstacle course at noise 0, the KNOWN cells of a map built
// from a 10-frame walk have an RMS error of at most 3 cm against the
// simulator's ground truth (cells within one cell of a height discontinuity
// excluded and counted).

#include <cmath>
#include <memory>
#include <vector>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"
#include "tests/support/terrain_truth.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;

TEST(LocusSolverObstacleCourse, KnownCellsRmsAtMost3cmAtNoiseZero) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.0, 11);
  auto walk_frames = ::locus::testing::AcquireAndPreprocess(walk, 10);
  ASSERT_THAT(walk_frames, IsOk());
  const auto& newest_first = walk_frames->newest_first;

  MapSpec spec;
  spec.polygon = ::locus::testing::GroundSeenByTenStepWalk();
  spec.resolution_m = 0.05;
  auto map = LocusSolver().Solve(spec, newest_first);
  ASSERT_THAT(map, IsOk());

  const ::locus::testing::KnownCellScore score = ::locus::testing::ScoreKnownCells(
      *map, [&walk](double x, double y) { return walk.terrain().HeightAt(x, y); }, 0.10);
  std::printf(
      "obstacle course, noise 0, 5 cm cells: %ld KNOWN cells scored, RMS %.4f m; "
      "%ld KNOWN cells within one cell of a discontinuity excluded (RMS with them %.4f m); "
      "labels known/occluded/unknown %ld/%ld/%ld\n",
      static_cast<long>(score.scored), score.rms_m, static_cast<long>(score.excluded),
      score.rms_all_m, static_cast<long>(map->stats.cells_known),
      static_cast<long>(map->stats.cells_occluded), static_cast<long>(map->stats.cells_unknown));
  EXPECT_LE(score.rms_m, 0.03);
  // The walk sees most of this region: a solver that labelled little would
  // pass the RMS test vacuously.
  EXPECT_GT(score.scored, 0.5 * map->grid.size());
  EXPECT_LT(score.excluded, 0.1 * score.scored);
}

}  // namespace
}  // namespace locus::core
