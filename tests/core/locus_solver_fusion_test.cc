// The fused policy: agreeing images sharpen a cell, a changed scene is won by
// the newer image, and at the paper's 10 cm range noise fusion beats the
// newest-image policy by at least 30% RMS.

#include <memory>
#include <vector>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"
#include "tests/support/terrain_truth.h"

namespace locus::core {
namespace {

using ::locus::testing::AnalyticPlane;
using ::locus::testing::IsOk;
using ::locus::testing::RenderPlaneFrame;

MapSpec PatchAhead(MapPolicy policy) {
  MapSpec spec;
  spec.polygon.vertices_m = {{3, -0.5}, {4, -0.5}, {4, 0.5}, {3, 0.5}};
  spec.resolution_m = 0.05;
  spec.policy = policy;
  return spec;
}

TEST(LocusSolverFusion, AgreeingImagesGiveASmallerStddevThanEither) {
  auto a = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  auto b = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.5, 0.0}, 0.0, 2));
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  const PreprocessedFrame* newest_first[] = {&*b, &*a};
  auto newest = LocusSolver().Solve(PatchAhead(MapPolicy::kNewest), newest_first);
  auto fused = LocusSolver().Solve(PatchAhead(MapPolicy::kFused), newest_first);
  ASSERT_THAT(newest, IsOk());
  ASSERT_THAT(fused, IsOk());
  ASSERT_GT(fused->stats.cells_known, 0);
  EXPECT_EQ(fused->stats.subimages_used, 2);
  EXPECT_EQ(newest->stats.subimages_used, 1);
  for (std::size_t i = 0; i < fused->grid.size(); ++i) {
    if (fused->LabelAt(i) != CellLabel::kKnown) continue;
    ASSERT_EQ(newest->LabelAt(i), CellLabel::kKnown);
    EXPECT_LT(fused->stddev_m[i], newest->stddev_m[i]);
    EXPECT_NEAR(fused->elevation_m[i], 0.0, 0.01);
  }
}

TEST(LocusSolverFusion, NewerImageWinsWhenTheSceneChanged) {
  // A rock moved: the older image saw the ground 20 cm lower.
  auto old_frame = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  auto new_frame = PreprocessFrame(RenderPlaneFrame({0.2, 0.0, 0.0}, {0.0, 0.0}, 0.0, 2));
  ASSERT_THAT(old_frame, IsOk());
  ASSERT_THAT(new_frame, IsOk());
  const PreprocessedFrame* newest_first[] = {&*new_frame, &*old_frame};
  auto fused = LocusSolver().Solve(PatchAhead(MapPolicy::kFused), newest_first);
  ASSERT_THAT(fused, IsOk());
  ASSERT_GT(fused->stats.cells_known, 0);
  for (std::size_t i = 0; i < fused->grid.size(); ++i) {
    if (fused->LabelAt(i) == CellLabel::kKnown) {
      ASSERT_NEAR(fused->elevation_m[i], 0.2, 0.01);
    }
  }
}

TEST(LocusSolverFusion, AtTenCentimetreNoiseFusedRmsIsAtLeast30PercentBelowNewest) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.10, 11);
  auto walk_frames = ::locus::testing::AcquireAndPreprocess(walk, 10);
  ASSERT_THAT(walk_frames, IsOk());
  const auto& newest_first = walk_frames->newest_first;

  MapSpec spec;
  spec.polygon = ::locus::testing::GroundSeenByTenStepWalk();
  spec.resolution_m = 0.05;
  const auto truth = [&walk](double x, double y) { return walk.terrain().HeightAt(x, y); };
  spec.policy = MapPolicy::kNewest;
  auto newest = LocusSolver().Solve(spec, newest_first);
  spec.policy = MapPolicy::kFused;
  auto fused = LocusSolver().Solve(spec, newest_first);
  ASSERT_THAT(newest, IsOk());
  ASSERT_THAT(fused, IsOk());
  const auto newest_score = ::locus::testing::ScoreKnownCells(*newest, truth, 0.10);
  const auto fused_score = ::locus::testing::ScoreKnownCells(*fused, truth, 0.10);
  std::printf(
      "noise 0.10 m, 10 frames, 5 cm cells: newest RMS %.4f m over %ld cells, fused RMS "
      "%.4f m over %ld cells (%.0f%% lower)\n",
      newest_score.rms_m, static_cast<long>(newest_score.scored), fused_score.rms_m,
      static_cast<long>(fused_score.scored),
      100.0 * (1.0 - fused_score.rms_m / newest_score.rms_m));
  EXPECT_LE(newest_score.rms_m, 0.10);
  EXPECT_LE(fused_score.rms_m, 0.7 * newest_score.rms_m);
  EXPECT_GT(fused_score.scored, 0.5 * fused->grid.size());
  EXPECT_EQ(fused->stats.cells_known, newest->stats.cells_known);
}

}  // namespace
}  // namespace locus::core
