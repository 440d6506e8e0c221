// The paper's three causes of time-varying elevation error (section 6) in
// the simulator: the temperature drift over a drift walk, the reflectance
// bias of the ground's material, the noise growing at grazing incidence;
// and the drift walk's ground (slopes up to 15 degrees, three materials).

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/drift_walk.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;

// Measured minus true range of every hit pixel of one frame of `terrain`
// with the sensor 2 m above the origin, and each pixel's cos(incidence).
struct PixelErrors {
  std::vector<double> error_m;
  std::vector<uint16_t> reflectance;
};

PixelErrors ErrorsOf(const HeightField& terrain, const ScannerSimOptions& options) {
  const ScannerSimulator sim(terrain, options, 7);
  const core::RangeFrame frame = sim.Acquire(LevelRobotAt({0.0, 0.0, terrain.HeightAt(0, 0) + 2.0}),
                                             DefaultSensorInBody(), "test", 1, 0);
  const std::vector<float> truth = sim.TrueRangeImage(frame.sensor_in_world);
  PixelErrors out;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (std::isnan(truth[i])) continue;
    out.error_m.push_back(frame.conversion.MetresFromCounts(frame.range_counts[i]) - truth[i]);
    out.reflectance.push_back(frame.reflectance[i]);
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / v.size();
}

double StdDev(const std::vector<double>& v) {
  const double mean = Mean(v);
  double sum = 0.0;
  for (double x : v) sum += (x - mean) * (x - mean);
  return std::sqrt(sum / v.size());
}

TEST(DriftErrors, TheTemperatureSwings30FAndTheRangeDrifts1cmPerDegree) {
  const DriftWalk walk(DriftWalkOptions{});
  EXPECT_DOUBLE_EQ(walk.TemperatureF(0), 50.0);
  EXPECT_NEAR(walk.TemperatureF(371 / 2), 80.0, 0.01);  // up ...
  EXPECT_NEAR(walk.TemperatureF(371), 50.0, 1e-9);      // ... and back down
  EXPECT_NEAR(walk.TemperatureDriftM(371 / 2), 0.30, 1e-4);
  EXPECT_LT(walk.TemperatureDriftM(50), walk.TemperatureDriftM(100));
}

TEST(DriftErrors, DarkerGroundReadsFarther) {
  const HeightField plane = MakePlane(0.0, {-10.0, -10.0}, {20.0, 10.0}, 0.05);
  ScannerSimOptions options;
  options.scene_errors.dark_bias_m = 0.10;
  const PixelErrors white = ErrorsOf(plane, options);
  options.albedo = [](double, double) { return 0.25; };  // wet grass
  const PixelErrors wet = ErrorsOf(plane, options);
  options.albedo = [](double, double) { return 0.6; };  // dry grass
  const PixelErrors dry = ErrorsOf(plane, options);
  EXPECT_NEAR(Mean(white.error_m), 0.0, 0.003);
  EXPECT_NEAR(Mean(wet.error_m), 0.75 * 0.10, 0.003);
  EXPECT_NEAR(Mean(dry.error_m), 0.40 * 0.10, 0.003);
  // And looks darker in the reflectance image; without dark_bias_m the
  // albedo changes the reflectance alone.
  ASSERT_EQ(wet.reflectance.size(), white.reflectance.size());
  EXPECT_NEAR(static_cast<double>(wet.reflectance[1000]) / white.reflectance[1000], 0.25, 0.01);
  options.scene_errors.dark_bias_m = 0.0;
  EXPECT_NEAR(Mean(ErrorsOf(plane, options).error_m), 0.0, 0.003);
}

TEST(DriftErrors, GrazingReturnsAreNoisierThanSquareOnes) {
  // Seen from the default mount, a 15 degree slope facing the scanner meets
  // its rays nearer square on than level ground, and one facing away nearer
  // grazing.
  ScannerSimOptions options;
  options.range_noise_sigma_m = 0.10;
  options.scene_errors.incidence_noise = true;
  const Eigen::Vector2d lo(-10.0, -10.0), hi(20.0, 10.0);
  const double facing = StdDev(ErrorsOf(MakeSlope(0.2618, 3.14159, lo, hi, 0.05), options).error_m);
  const double level = StdDev(ErrorsOf(MakePlane(0.0, lo, hi, 0.05), options).error_m);
  const double away = StdDev(ErrorsOf(MakeSlope(0.2618, 0.0, lo, hi, 0.05), options).error_m);
  EXPECT_LT(facing, level);
  EXPECT_LT(level, away);
  EXPECT_GT(facing, 0.10);  // never below the square-on sigma
  options.scene_errors.incidence_noise = false;
  EXPECT_NEAR(StdDev(ErrorsOf(MakeSlope(0.2618, 0.0, lo, hi, 0.05), options).error_m), 0.10, 0.01);
}

TEST(DriftErrors, TheWalksGroundHasSlopesUpTo15DegreesAndThreeMaterials) {
  const DriftWalkOptions options;
  const DriftWalk walk(options);
  const HeightField ground = MakeDriftTerrain(options);
  double steepest = 0.0;
  std::set<std::string> materials;
  for (double x = 0.0; x <= options.steps * options.step_length_m; x += 0.5) {
    for (double y = -2.0; y <= 2.0; y += 0.5) {
      steepest = std::max(steepest, ground.GradientAt(x, y).norm());
    }
    materials.insert(std::string(walk.MaterialAt(x, 0.0).name));
  }
  EXPECT_LE(std::atan(steepest), 0.2618 + 0.005);
  EXPECT_GT(std::atan(steepest), 0.17);  // 10 degrees at least somewhere
  EXPECT_EQ(materials, (std::set<std::string>{"dry grass", "soil", "wet grass"}));
}

}  // namespace
}  // namespace locus::sim
