// A map built from its frames handed over in batches (LocusMapAccumulator)
// is the map LocusSolver::Solve builds from them all at once, bit for bit,
// statistics included, in both policies and however the frames are cut.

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
using ::locus::testing::StatusIs;

// Bit for bit (unset cells hold NaN, which == would call different).
bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

MapSpec WalkSpec(MapPolicy policy) {
  MapSpec spec;
  spec.polygon = GroundSeenByTenStepWalk();
  spec.resolution_m = 0.05;  // 25,200 cells
  spec.band = ElevationBand{-1.0, 1.5};
  spec.policy = policy;
  return spec;
}

// The map of `frames` cut into batches of the given sizes, in order.
ElevationMap Batched(const MapSpec& spec, const std::vector<const PreprocessedFrame*>& frames,
                     const std::vector<int>& batch_sizes) {
  absl::StatusOr<LocusMapAccumulator> accumulator = LocusMapAccumulator::Create(spec);
  EXPECT_THAT(accumulator, IsOk());
  std::size_t next = 0;
  for (const int size : batch_sizes) {
    EXPECT_THAT(accumulator->Add(absl::MakeConstSpan(frames).subspan(next, size)), IsOk());
    next += size;
  }
  EXPECT_EQ(next, frames.size());
  return std::move(*accumulator).Finish();
}

void ExpectSameMap(const ElevationMap& batched, const ElevationMap& at_once) {
  EXPECT_EQ(batched.label, at_once.label);
  EXPECT_TRUE(SameBits(batched.elevation_m, at_once.elevation_m));
  EXPECT_TRUE(SameBits(batched.stddev_m, at_once.stddev_m));
  EXPECT_TRUE(SameBits(batched.upper_bound_m, at_once.upper_bound_m));
  EXPECT_EQ(batched.stats.images_examined, at_once.stats.images_examined);
  EXPECT_EQ(batched.stats.subimages_used, at_once.stats.subimages_used);
  EXPECT_EQ(batched.stats.cells_known, at_once.stats.cells_known);
  EXPECT_EQ(batched.stats.cells_occluded, at_once.stats.cells_occluded);
}

TEST(LocusMapAccumulator, BatchedMapsAreTheMapBuiltFromAllFramesAtOnce) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.05, 3);
  auto frames = AcquireAndPreprocess(walk, 10);
  ASSERT_THAT(frames, IsOk());
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    SCOPED_TRACE(policy == MapPolicy::kNewest ? "newest" : "fused");
    const MapSpec spec = WalkSpec(policy);
    absl::StatusOr<ElevationMap> at_once = LocusSolver().Solve(spec, frames->newest_first);
    ASSERT_THAT(at_once, IsOk());
    ASSERT_GT(at_once->stats.cells_known, 8'000);
    ASSERT_GT(at_once->stats.cells_occluded, 50);
    ASSERT_GT(at_once->stats.subimages_used, 5);
    for (const std::vector<int>& cut :
         {std::vector<int>{10}, {1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, {3, 3, 4}, {1, 0, 9}}) {
      SCOPED_TRACE(::testing::PrintToString(cut));
      ExpectSameMap(Batched(spec, frames->newest_first, cut), *at_once);
    }
  }
}

TEST(LocusMapAccumulator, MaxImagesCapsTheFramesAddedInAll) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.05, 3);
  auto frames = AcquireAndPreprocess(walk, 6);
  ASSERT_THAT(frames, IsOk());
  MapSpec spec = WalkSpec(MapPolicy::kFused);
  spec.max_images = 4;
  absl::StatusOr<ElevationMap> at_once = LocusSolver().Solve(spec, frames->newest_first);
  ASSERT_THAT(at_once, IsOk());
  EXPECT_EQ(at_once->stats.images_examined, 4);
  absl::StatusOr<LocusMapAccumulator> accumulator = LocusMapAccumulator::Create(spec);
  ASSERT_THAT(accumulator, IsOk());
  const auto all = absl::MakeConstSpan(frames->newest_first);
  ASSERT_THAT(accumulator->Add(all.subspan(0, 3)), IsOk());
  EXPECT_FALSE(accumulator->Settled());
  ASSERT_THAT(accumulator->Add(all.subspan(3, 3)), IsOk());
  EXPECT_EQ(accumulator->frames_added(), 4);
  EXPECT_TRUE(accumulator->Settled());
  ExpectSameMap(std::move(*accumulator).Finish(), *at_once);
}

TEST(LocusMapAccumulator, NewestSettlesOnceEveryCellIsKnownAndFusedNever) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kField, 0.0, 3);
  auto frames = AcquireAndPreprocess(walk, 2);
  ASSERT_THAT(frames, IsOk());
  // A 1 m square 3 m ahead of the newest pose, in full view on open ground.
  const Eigen::Vector3d body = frames->newest_first[0]->frame.robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5;
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    MapSpec spec;
    spec.polygon = Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}};
    spec.resolution_m = 0.05;
    spec.band = ElevationBand{-2.0, 2.0};
    spec.policy = policy;
    absl::StatusOr<LocusMapAccumulator> accumulator = LocusMapAccumulator::Create(spec);
    ASSERT_THAT(accumulator, IsOk());
    EXPECT_FALSE(accumulator->Settled());
    ASSERT_THAT(accumulator->Add(absl::MakeConstSpan(frames->newest_first).subspan(0, 1)), IsOk());
    EXPECT_EQ(accumulator->Settled(), policy == MapPolicy::kNewest);
    const ElevationMap map = std::move(*accumulator).Finish();
    EXPECT_EQ(map.stats.cells_known, static_cast<int64_t>(map.grid.size()));
  }
}

TEST(LocusMapAccumulator, ABandIsRequired) {
  MapSpec spec = WalkSpec(MapPolicy::kNewest);
  spec.band.reset();
  EXPECT_THAT(LocusMapAccumulator::Create(spec),
              StatusIs(absl::StatusCode::kInvalidArgument, ::testing::HasSubstr("band")));
}

}  // namespace
}  // namespace locus::core
