// The map work is spread over worker threads that take tiles of the grid as
// they finish one: on 1, 2 and 3 threads a map is the same bit for bit, in
// both policies, statistics included.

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

// Bit for bit (unset cells hold NaN, which == would call different).
bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(LocusSolverThreads, MapsAreTheSameOnOneTwoAndThreeThreads) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.05, 3);
  auto frames = AcquireAndPreprocess(walk, 10);
  ASSERT_THAT(frames, IsOk());
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    MapSpec spec;
    // 10.5 m x 6 m at 3 cm: 70,000 cells, enough for three workers.
    spec.polygon = GroundSeenByTenStepWalk();
    spec.resolution_m = 0.03;
    spec.policy = policy;
    std::vector<ElevationMap> maps;
    for (const int threads : {1, 2, 3}) {
      LocusSolverOptions options;
      options.threads = threads;
      auto map = LocusSolver(options).Solve(spec, frames->newest_first);
      ASSERT_THAT(map, IsOk());
      maps.push_back(*std::move(map));
    }
    ASSERT_GE(maps[0].grid.size(), 60'000u);
    ASSERT_GT(maps[0].stats.cells_known, 20'000);
    ASSERT_GT(maps[0].stats.cells_occluded, 100);
    for (std::size_t m = 1; m < maps.size(); ++m) {
      EXPECT_EQ(maps[m].label, maps[0].label);
      EXPECT_TRUE(SameBits(maps[m].elevation_m, maps[0].elevation_m)) << m + 1 << " threads";
      EXPECT_TRUE(SameBits(maps[m].stddev_m, maps[0].stddev_m)) << m + 1 << " threads";
      EXPECT_TRUE(SameBits(maps[m].upper_bound_m, maps[0].upper_bound_m)) << m + 1 << " threads";
      EXPECT_EQ(maps[m].stats.cells_known, maps[0].stats.cells_known);
      EXPECT_EQ(maps[m].stats.cells_occluded, maps[0].stats.cells_occluded);
      EXPECT_EQ(maps[m].stats.subimages_used, maps[0].stats.subimages_used);
    }
  }
}

}  // namespace
}  // namespace locus::core
