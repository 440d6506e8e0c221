// The simulated walk moves the body in discrete steps along its heading, one
// frame per step, with a level body at the set height and every foot on the
// ground.

#include <cmath>
#include <memory>
#include <numbers>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::sim {
namespace {

void ExpectFeetOnTheGround(const HeightField& terrain, const core::RobotState& robot) {
  ASSERT_EQ(robot.legs.size(), static_cast<std::size_t>(kHexapodLegCount));
  for (int i = 0; i < kHexapodLegCount; ++i) {
    const core::LegState& leg = robot.legs[i];
    EXPECT_TRUE(leg.in_contact) << i;
    EXPECT_DOUBLE_EQ(leg.foot_in_body_m.x(), kHexapodFeetXyBodyM[i][0]) << i;
    EXPECT_DOUBLE_EQ(leg.foot_in_body_m.y(), kHexapodFeetXyBodyM[i][1]) << i;
    const Eigen::Vector3d foot_world = robot.body_in_world * leg.foot_in_body_m;
    EXPECT_NEAR(foot_world.z(), terrain.HeightAt(foot_world.x(), foot_world.y()), 1e-9) << i;
  }
}

void ExpectLevelBodyAtHeight(const HeightField& terrain, const core::RobotState& robot,
                             double body_height_m) {
  const Eigen::Vector3d body = robot.body_in_world.translation();
  EXPECT_NEAR(body.z() - terrain.HeightAt(body.x(), body.y()), body_height_m, 1e-9);
  EXPECT_TRUE((robot.body_in_world.linear() * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

double Yaw(const core::Pose3& pose) {
  const Eigen::Vector3d x = pose.linear() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

TEST(WalkStepsTest, StraightWalkMovesOneStepPerFrame) {
  const HeightField terrain = MakeRollingField(8);
  SimulatedWalk walk(terrain, WalkOptions{}, ScannerSimOptions{}, 8);
  const Eigen::Vector3d start = walk.robot().body_in_world.translation();
  EXPECT_NEAR(start.x(), 0.0, 1e-12);
  EXPECT_NEAR(start.y(), 0.0, 1e-12);
  for (uint64_t n = 1; n <= 6; ++n) {
    const core::RangeFrame frame = walk.NextFrame();
    EXPECT_EQ(frame.frame_id, n);
    EXPECT_EQ(frame.acquired_ns, kDefaultWalkEpochNs + static_cast<int64_t>(n - 1) * 2'000'000'000);
    EXPECT_EQ(walk.frames_acquired(), n);
    const Eigen::Vector3d body = frame.robot.body_in_world.translation();
    EXPECT_NEAR(body.x(), 0.5 * (n - 1), 1e-12) << "the first frame is at the start, no move";
    EXPECT_NEAR(body.y(), 0.0, 1e-12);
    EXPECT_NEAR(Yaw(frame.robot.body_in_world), 0.0, 1e-12);
    EXPECT_TRUE(frame.robot.body_in_world.isApprox(walk.robot().body_in_world));
    ExpectLevelBodyAtHeight(terrain, frame.robot, 2.0);
    ExpectFeetOnTheGround(terrain, frame.robot);
  }
}

TEST(WalkStepsTest, TurningWalkFollowsAnArcInStepsOfStepLength) {
  const HeightField terrain = MakeObstacleCourse(4);
  WalkOptions options;
  options.step_length_m = 0.4;
  options.body_height_m = 1.8;
  options.turn_per_step_rad = 0.1;
  options.start_xy_m = Eigen::Vector2d(2.0, -1.0);
  options.start_yaw_rad = 0.5;
  options.step_period_ns = 500'000'000;
  SimulatedWalk walk(terrain, options, ScannerSimOptions{}, 4, "arc");
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (int n = 1; n <= 5; ++n) {
    const core::RangeFrame frame = walk.NextFrame();
    EXPECT_EQ(frame.source_id, "arc");
    EXPECT_EQ(frame.acquired_ns, kDefaultWalkEpochNs + (n - 1) * 500'000'000LL);
    const Eigen::Vector2d xy = frame.robot.body_in_world.translation().head<2>();
    EXPECT_NEAR(Yaw(frame.robot.body_in_world), 0.5 + 0.1 * (n - 1), 1e-9);
    if (n == 1) {
      EXPECT_TRUE(xy.isApprox(options.start_xy_m));
    } else {
      EXPECT_NEAR((xy - previous).norm(), 0.4, 1e-9);
      // The chord's heading is half-way through the step's turn.
      const Eigen::Vector2d d = xy - previous;
      EXPECT_NEAR(std::atan2(d.y(), d.x()), 0.5 + 0.1 * (n - 2) + 0.05, 1e-9);
    }
    previous = xy;
    ExpectLevelBodyAtHeight(terrain, frame.robot, 1.8);
    ExpectFeetOnTheGround(terrain, frame.robot);
  }
}

TEST(WalkStepsTest, FeetReachIntoTheDitch) {
  // Start with the front feet (x = +1.2) over the ditch floor at x = 17.
  const HeightField terrain = MakeObstacleCourse(1);
  WalkOptions options;
  options.start_xy_m = Eigen::Vector2d(15.8, 0.0);
  SimulatedWalk walk(terrain, options, ScannerSimOptions{}, 1);
  const core::RobotState robot = walk.NextFrame().robot;
  ExpectFeetOnTheGround(terrain, robot);
  EXPECT_LT(robot.legs[0].foot_in_body_m.z(), robot.legs[2].foot_in_body_m.z() - 0.3);
}

TEST(WalkStepsTest, OwnsItsTerrainWhenGivenOne) {
  auto terrain =
      std::make_shared<const HeightField>(MakePlane(0.25, {-5.0, -5.0}, {15.0, 5.0}, 0.05));
  std::weak_ptr<const HeightField> weak = terrain;
  SimulatedWalk walk(std::move(terrain), WalkOptions{}, ScannerSimOptions{}, 2);
  EXPECT_FALSE(weak.expired());
  const core::RangeFrame frame = walk.NextFrame();
  EXPECT_NEAR(frame.robot.body_in_world.translation().z(), 2.25, 1e-9);
}

}  // namespace
}  // namespace locus::sim
