// Range noise is zero-mean Gaussian with the configured sigma, the frame
// reports the precision it has, and a bias shifts every range.

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;

struct ErrorStats {
  double mean = 0.0;
  double stddev = 0.0;
  int count = 0;
};

// Measured minus true range over every hit pixel of one frame.
ErrorStats RangeErrors(double sigma, double bias, uint64_t seed) {
  const HeightField plane = MakePlane(0.0, {-20.0, -20.0}, {30.0, 30.0}, 0.05);
  ScannerSimOptions options;
  options.range_noise_sigma_m = sigma;
  options.range_bias_m = bias;
  const ScannerSimulator sim(plane, options, seed);
  const core::RangeFrame frame =
      sim.Acquire(LevelRobotAt({0.0, 0.0, 2.0}), DefaultSensorInBody(), "test", 1, 0);
  const std::vector<float> truth = sim.TrueRangeImage(frame.sensor_in_world);
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (std::isnan(truth[i])) continue;
    const double error = frame.conversion.MetresFromCounts(frame.range_counts[i]) - truth[i];
    sum += error;
    sum_sq += error * error;
    ++n;
  }
  ErrorStats stats;
  stats.count = n;
  stats.mean = sum / n;
  stats.stddev = std::sqrt(sum_sq / n - stats.mean * stats.mean);
  return stats;
}

TEST(RangeNoiseStatisticsTest, SampleStddevIsWithinTenPercentOfSigma) {
  for (const double sigma : {0.05, 0.10, 0.15}) {
    const ErrorStats stats = RangeErrors(sigma, 0.0, 42);
    ASSERT_GT(stats.count, 60000);
    EXPECT_NEAR(stats.stddev, sigma, 0.1 * sigma) << sigma;
    EXPECT_NEAR(stats.mean, 0.0, 5.0 * sigma / std::sqrt(stats.count) + 0.002) << sigma;
  }
}

TEST(RangeNoiseStatisticsTest, BiasShiftsTheMeanRange) {
  const ErrorStats stats = RangeErrors(0.1, 0.05, 42);
  EXPECT_NEAR(stats.mean, 0.05, 0.003);
}

TEST(RangeNoiseStatisticsTest, FrameReportsTheLargerOfNoiseAndQuantisation) {
  const HeightField plane = MakePlane(0.0, {-5.0, -5.0}, {10.0, 5.0}, 0.05);
  ScannerSimOptions options;
  options.conversion.range_stddev_m = 0.5;  // overwritten by the simulator
  const core::RobotState robot = LevelRobotAt({0.0, 0.0, 2.0});
  const core::RangeFrame quiet =
      ScannerSimulator(plane, options, 1).Acquire(robot, DefaultSensorInBody(), "t", 1, 0);
  EXPECT_DOUBLE_EQ(quiet.conversion.range_stddev_m,
                   options.conversion.scale_m_per_count / std::sqrt(12.0));
  options.range_noise_sigma_m = 0.12;
  const core::RangeFrame noisy =
      ScannerSimulator(plane, options, 1).Acquire(robot, DefaultSensorInBody(), "t", 1, 0);
  EXPECT_DOUBLE_EQ(noisy.conversion.range_stddev_m, 0.12);
}

}  // namespace
}  // namespace locus::sim
