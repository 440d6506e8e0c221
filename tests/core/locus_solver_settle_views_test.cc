// LocusSolverOptions::settle_views: a cell takes no older frame once that
// many frames have said something of it (KNOWN or OCCLUDED), or twice that
// many have had its line in view. Over generated
// terrain (an obstacle-course walk), the newest policy's map then differs
// from the map of every frame only in cells the newer frames shadow: cells
// it leaves not KNOWN, which no one of the newest settle_views frames places
// either; its KNOWN cells are the exhaustive map's, bit for bit. Under the
// fused policy a cell that each of the newest frames places fuses exactly
// those, so the map is the map of the newest settle_views frames, and the
// accumulator settles then. A robot standing still (one view again and
// again) settles a map after twice settle_views frames, cells its view
// cannot place included, and the map is that one view's.

#include <cstring>
#include <vector>

#include "core/locus_solver.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AcquireAndPreprocess;
using ::locus::testing::GroundSeenByTenStepWalk;
using ::locus::testing::IsOk;

bool SameFloat(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

bool SameCell(const ElevationMap& a, const ElevationMap& b, std::size_t i) {
  return a.label[i] == b.label[i] && SameFloat(a.elevation_m[i], b.elevation_m[i]) &&
         SameFloat(a.stddev_m[i], b.stddev_m[i]) &&
         SameFloat(a.upper_bound_m[i], b.upper_bound_m[i]);
}

bool Known(const ElevationMap& map, std::size_t i) {
  return map.label[i] == static_cast<uint8_t>(CellLabel::kKnown);
}

ElevationMap Solve(const MapSpec& spec, absl::Span<const PreprocessedFrame* const> frames,
                   int settle_views) {
  LocusSolverOptions options;
  options.settle_views = settle_views;
  absl::StatusOr<ElevationMap> map = LocusSolver(options).Solve(spec, frames);
  EXPECT_THAT(map, IsOk());
  return map.ok() ? *std::move(map) : ElevationMap{};
}

TEST(LocusSolverSettleViews, NewestMapsDifferOnlyInCellsTheNewerFramesShadow) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 7);
  auto frames = AcquireAndPreprocess(walk, 32);
  ASSERT_THAT(frames, IsOk());
  MapSpec spec;
  spec.polygon = GroundSeenByTenStepWalk();
  spec.resolution_m = 0.05;
  spec.band = ElevationBand{-1.0, 1.5};
  spec.policy = MapPolicy::kNewest;
  const auto all = absl::MakeConstSpan(frames->newest_first);
  const ElevationMap every_frame = Solve(spec, all, 0);
  for (const int settle_views : {4, 8}) {
    SCOPED_TRACE(settle_views);
    const ElevationMap settled = Solve(spec, all, settle_views);
    const ElevationMap newest_few = Solve(spec, all.subspan(0, settle_views), 0);
    ASSERT_EQ(settled.label.size(), every_frame.label.size());
    int differing = 0;
    for (std::size_t i = 0; i < settled.label.size(); ++i) {
      if (Known(settled, i)) {
        ASSERT_TRUE(SameCell(settled, every_frame, i)) << "KNOWN cell " << i;
        continue;
      }
      if (SameCell(settled, every_frame, i)) continue;
      ++differing;
      // Shadowed by the newer frames: none of the newest settle_views places it.
      ASSERT_FALSE(Known(newest_few, i)) << "cell " << i;
    }
    // The rule acts on this ground (an older frame from further back places
    // some of the cells the newer ones shadow), and only on a few cells.
    EXPECT_GT(differing, 0);
    EXPECT_LT(differing, static_cast<int>(settled.grid.size()) / 100);
    EXPECT_GT(settled.stats.cells_known, 8'000);
  }
}

TEST(LocusSolverSettleViews, FusedCellsFuseTheNewestFramesThatPlaceThem) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kField, 0.01, 3);
  auto frames = AcquireAndPreprocess(walk, 6);
  ASSERT_THAT(frames, IsOk());
  // A 1 m square 3 m ahead of the newest pose, on open ground every frame sees.
  const Eigen::Vector3d body = frames->newest_first[0]->frame.robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5;
  MapSpec spec;
  spec.polygon = Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}};
  spec.resolution_m = 0.05;
  spec.band = ElevationBand{-2.0, 2.0};
  spec.policy = MapPolicy::kFused;
  const auto all = absl::MakeConstSpan(frames->newest_first);
  constexpr int kSettleViews = 3;
  for (int k = 0; k < kSettleViews; ++k) {
    const ElevationMap alone = Solve(spec, all.subspan(k, 1), 0);
    ASSERT_EQ(alone.stats.cells_known, static_cast<int64_t>(alone.grid.size())) << "frame " << k;
  }
  const ElevationMap settled = Solve(spec, all, kSettleViews);
  const ElevationMap newest_few = Solve(spec, all.subspan(0, kSettleViews), 0);
  const ElevationMap every_frame = Solve(spec, all, 0);
  int differs_from_every_frame = 0;
  for (std::size_t i = 0; i < settled.label.size(); ++i) {
    ASSERT_TRUE(SameCell(settled, newest_few, i)) << "cell " << i;
    differs_from_every_frame += !SameCell(settled, every_frame, i);
  }
  // The older frames would have moved the fused cells: the rule is what
  // leaves them out.
  EXPECT_GT(differs_from_every_frame, 0);

  LocusSolverOptions options;
  options.settle_views = kSettleViews;
  absl::StatusOr<LocusMapAccumulator> accumulator = LocusMapAccumulator::Create(spec, options);
  ASSERT_THAT(accumulator, IsOk());
  ASSERT_THAT(accumulator->Add(all.subspan(0, kSettleViews - 1)), IsOk());
  EXPECT_FALSE(accumulator->Settled());
  ASSERT_THAT(accumulator->Add(all.subspan(kSettleViews - 1, 1)), IsOk());
  EXPECT_TRUE(accumulator->Settled());
}

TEST(LocusSolverSettleViews, ARobotStandingStillSettlesAfterTwiceSettleViewsFrames) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 7);
  auto frames = AcquireAndPreprocess(walk, 1);
  ASSERT_THAT(frames, IsOk());
  // A foothold 7 m ahead of the robot, in the scanner's view: at that
  // range the view leaves part of it unplaced (hidden from the band's top
  // down behind small rises).
  const Eigen::Vector3d body = frames->newest_first[0]->frame.robot.body_in_world.translation();
  const double x0 = body.x() + 7.0, y0 = body.y();
  MapSpec spec;
  spec.polygon = Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}};
  spec.resolution_m = 0.025;
  spec.band = ElevationBand{-0.5, 0.5};
  constexpr int kSettleViews = 4;
  const std::vector<const PreprocessedFrame*> standing(40, frames->newest_first[0]);
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    SCOPED_TRACE(static_cast<int>(policy));
    spec.policy = policy;
    const ElevationMap one_view = Solve(spec, absl::MakeConstSpan(standing).subspan(0, 1), 0);
    // Cells the view has in sight but cannot place: without the count of
    // frames that looked, these would wait for every frame the store holds.
    ASSERT_GT(one_view.stats.cells_unknown, 100);
    LocusSolverOptions options;
    options.settle_views = kSettleViews;
    absl::StatusOr<LocusMapAccumulator> accumulator = LocusMapAccumulator::Create(spec, options);
    ASSERT_THAT(accumulator, IsOk());
    int added = 0;
    while (added < static_cast<int>(standing.size()) && !accumulator->Settled()) {
      ASSERT_THAT(accumulator->Add(absl::MakeConstSpan(standing).subspan(added, 1)), IsOk());
      ++added;
    }
    EXPECT_EQ(added, 2 * kSettleViews);
    const ElevationMap settled = std::move(*accumulator).Finish();
    // Newest: the one view's map. Fused: each placed cell fuses the view
    // settle_views times, as the map of that many copies does.
    const ElevationMap expected =
        policy == MapPolicy::kNewest
            ? one_view
            : Solve(spec, absl::MakeConstSpan(standing).subspan(0, kSettleViews), 0);
    for (std::size_t i = 0; i < settled.label.size(); ++i) {
      ASSERT_TRUE(SameCell(settled, expected, i)) << "cell " << i;
    }
  }
}

}  // namespace
}  // namespace locus::core
