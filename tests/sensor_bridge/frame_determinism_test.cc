// Everything the simulator makes is a function of its seed: the same seed
// gives the same terrain and the same frames, another seed different ones.

#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::LevelRobotAt;

TEST(FrameDeterminismTest, SameSeedSameFramesAcrossSimulators) {
  const HeightField plane = MakePlane(0.0, {-10.0, -10.0}, {20.0, 10.0}, 0.05);
  ScannerSimOptions options;
  options.range_noise_sigma_m = 0.1;
  const ScannerSimulator a(plane, options, 99);
  const ScannerSimulator b(plane, options, 99);
  const ScannerSimulator c(plane, options, 100);
  const core::RobotState robot = LevelRobotAt({0.0, 0.0, 2.0});
  const core::RangeFrame fa = a.Acquire(robot, DefaultSensorInBody(), "s", 3, 0);
  EXPECT_EQ(fa.range_counts, b.Acquire(robot, DefaultSensorInBody(), "s", 3, 0).range_counts);
  EXPECT_EQ(fa.reflectance, b.Acquire(robot, DefaultSensorInBody(), "s", 3, 0).reflectance);
  // Reacquiring a frame id reproduces it; another id or seed draws new noise.
  EXPECT_EQ(fa.range_counts, a.Acquire(robot, DefaultSensorInBody(), "s", 3, 0).range_counts);
  EXPECT_NE(fa.range_counts, a.Acquire(robot, DefaultSensorInBody(), "s", 4, 0).range_counts);
  EXPECT_NE(fa.range_counts, c.Acquire(robot, DefaultSensorInBody(), "s", 3, 0).range_counts);
}

TEST(FrameDeterminismTest, SameSeedSameWalk) {
  SimulatedWalk a = MakeScenarioWalk(Scenario::kObstacleCourse, 0.1, 5);
  SimulatedWalk b = MakeScenarioWalk(Scenario::kObstacleCourse, 0.1, 5);
  for (int i = 0; i < 3; ++i) {
    const core::RangeFrame fa = a.NextFrame();
    const core::RangeFrame fb = b.NextFrame();
    EXPECT_EQ(fa.range_counts, fb.range_counts);
    EXPECT_EQ(fa.reflectance, fb.reflectance);
    EXPECT_TRUE(fa.sensor_in_world.isApprox(fb.sensor_in_world));
  }
}

TEST(FrameDeterminismTest, TerrainsAreFunctionsOfTheirSeed) {
  EXPECT_EQ(MakeObstacleCourse(1).samples(), MakeObstacleCourse(1).samples());
  EXPECT_NE(MakeObstacleCourse(1).samples(), MakeObstacleCourse(2).samples());
  EXPECT_EQ(MakeRollingField(1).samples(), MakeRollingField(1).samples());
  EXPECT_NE(MakeRollingField(1).samples(), MakeRollingField(2).samples());
}

}  // namespace
}  // namespace locus::sim
