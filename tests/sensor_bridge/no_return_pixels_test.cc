// A pixel with no return (sky, beyond the range, off the terrain) has
// reflectance 0 and counts 0; every return has reflectance > 0.

#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;

struct Census {
  int hits = 0;
  int no_returns = 0;
};

// Checks the no-return convention pixel by pixel against the true ranges.
Census CheckNoReturnConvention(const ScannerSimulator& sim, const core::RangeFrame& frame) {
  const std::vector<float> truth = sim.TrueRangeImage(frame.sensor_in_world);
  Census census;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (std::isnan(truth[i])) {
      ++census.no_returns;
      EXPECT_EQ(frame.reflectance[i], 0) << i;
      EXPECT_EQ(frame.range_counts[i], 0) << i;
    } else {
      ++census.hits;
      EXPECT_GE(frame.reflectance[i], 200) << i;
      EXPECT_LE(frame.reflectance[i], core::kMaxCounts12Bit) << i;
      EXPECT_LE(truth[i], sim.effective_max_range_m()) << i;
    }
  }
  return census;
}

TEST(NoReturnPixelsTest, RaysLeavingTheTerrainHaveNoReturn) {
  const HeightField small = MakePlane(0.0, {-1.0, -3.0}, {4.0, 3.0}, 0.02);
  ScannerSimOptions options;
  options.range_noise_sigma_m = 0.1;
  const ScannerSimulator sim(small, options, 3);
  const core::RangeFrame frame =
      sim.Acquire(LevelRobotAt({0.0, 0.0, 2.0}), DefaultSensorInBody(), "t", 1, 0);
  const Census census = CheckNoReturnConvention(sim, frame);
  EXPECT_GT(census.hits, 1000);
  EXPECT_GT(census.no_returns, 1000);
}

TEST(NoReturnPixelsTest, TheSkyHasNoReturn) {
  const HeightField plane = MakePlane(0.0, {-20.0, -20.0}, {20.0, 20.0}, 0.05);
  const ScannerSimulator sim(plane, ScannerSimOptions{}, 3);
  // Pitched 40 degrees up: every ray rises.
  const core::Pose3 looking_up =
      core::PoseFromTranslationRpy({0.5, 0.0, 1.5}, 0.0, -40.0 * std::numbers::pi / 180.0, 0.0);
  const core::RangeFrame frame = sim.Acquire(LevelRobotAt({0.0, 0.0, 2.0}), looking_up, "t", 1, 0);
  EXPECT_EQ(CheckNoReturnConvention(sim, frame).hits, 0);
}

TEST(NoReturnPixelsTest, NothingReturnsBeyondTheMaximumRange) {
  const HeightField plane = MakePlane(0.0, {-20.0, -20.0}, {20.0, 20.0}, 0.05);
  ScannerSimOptions options;
  options.max_range_m = 5.0;
  const ScannerSimulator sim(plane, options, 3);
  EXPECT_DOUBLE_EQ(sim.effective_max_range_m(), 5.0);
  const core::RangeFrame frame =
      sim.Acquire(LevelRobotAt({0.0, 0.0, 2.0}), DefaultSensorInBody(), "t", 1, 0);
  const Census census = CheckNoReturnConvention(sim, frame);
  EXPECT_GT(census.hits, 1000);
  EXPECT_GT(census.no_returns, 1000);  // the far rows see the ground at 5-8 m
}

TEST(NoReturnPixelsTest, TheAmbiguityIntervalBoundsTheRange) {
  const HeightField plane = MakePlane(0.0, {-5.0, -5.0}, {5.0, 5.0}, 0.05);
  ScannerSimOptions options;
  options.max_range_m = 100.0;
  EXPECT_LE(ScannerSimulator(plane, options, 3).effective_max_range_m(), 40.0);
  options.conversion.ambiguity_interval_m = 12.0;
  EXPECT_DOUBLE_EQ(ScannerSimulator(plane, options, 3).effective_max_range_m(), 12.0);
}

}  // namespace
}  // namespace locus::sim
