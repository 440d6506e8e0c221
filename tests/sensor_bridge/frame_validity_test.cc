// Every generated frame is complete and internally consistent:
// sensor_in_world = body_in_world * sensor_in_body and
// core::ValidateRangeFrame accepts it.

#include <cmath>
#include <limits>

#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/status_matchers.h"

namespace locus::sim {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

void ExpectCompleteAndConsistent(const core::RangeFrame& frame, const std::string& source_id) {
  EXPECT_THAT(core::ValidateRangeFrame(frame), IsOk());
  EXPECT_TRUE(
      frame.sensor_in_world.isApprox(frame.robot.body_in_world * frame.sensor_in_body, 1e-12));
  EXPECT_TRUE(frame.sensor_in_body.isApprox(DefaultSensorInBody(), 1e-12));
  EXPECT_EQ(frame.source_id, source_id);
  EXPECT_EQ(frame.scanner.rows, 256);
  EXPECT_EQ(frame.scanner.cols, 256);
  EXPECT_EQ(frame.range_counts.size(), 256u * 256u);
  EXPECT_EQ(frame.reflectance.size(), 256u * 256u);
  EXPECT_DOUBLE_EQ(frame.sensor_temperature_c, 20.0);
  EXPECT_GE(frame.conversion.range_stddev_m, 0.1);
  for (const core::LegState& leg : frame.robot.legs) EXPECT_TRUE(leg.in_contact);
  int hits = 0;
  for (uint16_t r : frame.reflectance) hits += r > 0;
  EXPECT_GT(hits, 256 * 256 / 2) << "frame " << frame.frame_id;
}

TEST(FrameValidityTest, EveryWalkFrameOfBothScenariosValidates) {
  for (const Scenario scenario : {Scenario::kObstacleCourse, Scenario::kField}) {
    SimulatedWalk walk = MakeScenarioWalk(scenario, 0.1, 17, "validity");
    for (int i = 0; i < 12; ++i) {
      SCOPED_TRACE(std::string(ScenarioName(scenario)) + " frame " + std::to_string(i + 1));
      ExpectCompleteAndConsistent(walk.NextFrame(), "validity");
    }
  }
}

TEST(FrameValidityTest, TurningWalkFramesValidate) {
  const HeightField field = MakeRollingField(3);
  WalkOptions options;
  options.turn_per_step_rad = 0.2;
  ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = 0.1;
  SimulatedWalk walk(field, options, scanner, 3, "turning");
  for (int i = 0; i < 8; ++i) ExpectCompleteAndConsistent(walk.NextFrame(), "turning");
}

TEST(FrameValidityTest, OptionsValidateNamingTheField) {
  EXPECT_THAT(ScannerSimOptions{}.Validate(), IsOk());
  ScannerSimOptions options;
  options.range_noise_sigma_m = -0.1;
  EXPECT_THAT(options.Validate(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("range_noise_sigma_m")));
  options = ScannerSimOptions{};
  options.max_range_m = 0.0;
  EXPECT_THAT(options.Validate(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("max_range_m")));
  options = ScannerSimOptions{};
  options.scanner.rows = 1;
  EXPECT_THAT(options.Validate(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("scanner.rows")));
  WalkOptions walk;
  walk.body_height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(walk.Validate(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("body_height_m")));
  walk = WalkOptions{};
  walk.step_period_ns = 0;
  EXPECT_THAT(walk.Validate(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("step_period_ns")));
}

}  // namespace
}  // namespace locus::sim
