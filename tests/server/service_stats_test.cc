#include "server/service_stats.h"

#include <thread>
#include <vector>

#include "core/elevation_map.h"
#include "gtest/gtest.h"

namespace locus::server {
namespace {

TEST(ServiceStatsTest, CountsMapsAndTheirKnownAndOccludedCells) {
  ServiceStats stats;
  core::ElevationMap map;
  map.stats.cells_known = 10;
  map.stats.cells_occluded = 3;
  map.stats.cells_unknown = 100;
  stats.CountMapServed(map);
  stats.CountMapServed(map);
  stats.CountAcquired();
  const ServiceCounters counters = stats.counters();
  EXPECT_EQ(counters.maps_built, 2u);
  EXPECT_EQ(counters.points_computed, 26u);
  EXPECT_EQ(counters.images_acquired, 1u);
  EXPECT_EQ(counters.frames_stored, 0u);
}

TEST(ServiceStatsTest, CountsFromManyThreadsAddUp) {
  ServiceStats stats;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&stats] {
      for (int i = 0; i < 1000; ++i) {
        stats.CountAcquired();
        stats.CountStored();
        stats.CountRefused();
        stats.CountSubimages(2, 10);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  const ServiceCounters counters = stats.counters();
  EXPECT_EQ(counters.images_acquired, 4000u);
  EXPECT_EQ(counters.frames_stored, 4000u);
  EXPECT_EQ(counters.frames_refused, 4000u);
  EXPECT_EQ(counters.subimages_transferred, 8000u);
  EXPECT_EQ(counters.bytes_saved_by_subimaging, 40000u);
}

}  // namespace
}  // namespace locus::server
