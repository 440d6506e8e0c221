// Scenarios are named on the command line (--scenario) and build their
// terrain and a walk that owns it.

#include <utility>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/status_matchers.h"

namespace locus::sim {
namespace {

using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(ScenarioParsingTest, AcceptsTheTwoNames) {
  EXPECT_EQ(ParseScenario("obstacle-course").value(), Scenario::kObstacleCourse);
  EXPECT_EQ(ParseScenario("field").value(), Scenario::kField);
  for (const Scenario s : {Scenario::kObstacleCourse, Scenario::kField}) {
    EXPECT_EQ(ParseScenario(ScenarioName(s)).value(), s);
  }
}

TEST(ScenarioParsingTest, RejectsOtherNamesNamingTheFlag) {
  for (const char* name : {"", "Field", "obstacle_course", "parking-lot"}) {
    EXPECT_THAT(ParseScenario(name),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--scenario")))
        << name;
  }
}

TEST(ScenarioParsingTest, ScenarioTerrainsHaveTheirGrids) {
  EXPECT_DOUBLE_EQ(MakeScenarioTerrain(Scenario::kObstacleCourse, 1).resolution_m(), 0.02);
  EXPECT_DOUBLE_EQ(MakeScenarioTerrain(Scenario::kField, 1).resolution_m(), 0.05);
}

SimulatedWalk WalkFromAFactory() {
  SimulatedWalk walk = MakeScenarioWalk(Scenario::kField, 0.1, 9, "factory");
  walk.NextFrame();
  return walk;
}

TEST(ScenarioParsingTest, ScenarioWalkOwnsItsTerrainAndSurvivesMoves) {
  SimulatedWalk walk = WalkFromAFactory();
  SimulatedWalk moved = std::move(walk);
  const core::RangeFrame frame = moved.NextFrame();
  EXPECT_EQ(frame.frame_id, 2u);
  EXPECT_EQ(frame.source_id, "factory");
  EXPECT_NEAR(frame.robot.body_in_world.translation().x(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(moved.terrain().resolution_m(), 0.05);
  int hits = 0;
  for (uint16_t r : frame.reflectance) hits += r > 0;
  EXPECT_GT(hits, 256 * 256 / 2);
}

}  // namespace
}  // namespace locus::sim
