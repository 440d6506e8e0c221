// The PI controller of closed-loop elevation compensation (paper, section 6)
// against a simulated plant: the measured error of a step is the drift
// minus the correction in force, as when maps carry the correction.

#include "core/elevation_compensation.h"

#include <cmath>
#include <limits>
#include <vector>

#include "core/elevation_correction.h"
#include "core/field_error.h"
#include "core/locus_solver.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Runs `steps` steps of a plant whose map is `drift_m(step)` too low, six
// feet per step; the errors measured, in order.
template <typename Drift>
std::vector<double> RunPlant(CompensationState* state, int steps, Drift drift_m) {
  std::vector<double> errors;
  for (int i = 0; i < steps; ++i) {
    const uint64_t step = state->last_step + 1;
    const double error = drift_m(step) - state->CorrectionInForceM();
    errors.push_back(AdvanceCompensation(state, step, std::vector<double>(6, error)).error_m);
  }
  return errors;
}

TEST(ElevationCompensation, ClosedLoopDrivesAConstantErrorToZero) {
  CompensationState state;
  state.closed_loop = true;
  const std::vector<double> errors = RunPlant(&state, 100, [](uint64_t) { return 0.2; });
  EXPECT_DOUBLE_EQ(errors.front(), 0.2);
  EXPECT_LT(std::abs(errors.back()), 1e-3);
  EXPECT_NEAR(state.CorrectionInForceM(), 0.2, 1e-3);
  EXPECT_EQ(state.history.size(), 100u);
}

TEST(ElevationCompensation, ProportionalAloneLeavesASteadyErrorTheIntegralRemoves) {
  CompensationState proportional;
  proportional.closed_loop = true;
  proportional.gains = {.proportional = 0.1, .integral = 0.0};
  const std::vector<double> errors = RunPlant(&proportional, 200, [](uint64_t) { return 0.2; });
  // e = d - k e  =>  e = d / (1 + k).
  EXPECT_NEAR(errors.back(), 0.2 / 1.1, 1e-6);
}

TEST(ElevationCompensation, OpenLoopRecordsErrorsAndCorrectsNothing) {
  CompensationState state;
  const std::vector<double> errors =
      RunPlant(&state, 10, [](uint64_t step) { return 0.01 * step; });
  EXPECT_DOUBLE_EQ(errors.back(), 0.1);
  EXPECT_EQ(state.CorrectionInForceM(), 0.0);
  EXPECT_EQ(state.integral_error_m, 0.0);
  EXPECT_FALSE(state.history.back().closed_loop);
  EXPECT_NEAR(state.RecentMeanErrorM(), 0.055, 1e-12);
}

TEST(ElevationCompensation, AStepWithoutAMapLeavesTheCorrectionAlone) {
  CompensationState state;
  state.closed_loop = true;
  AdvanceCompensation(&state, 1, {0.1});
  const double before = state.delta_z_m;
  const CompensationStep step = AdvanceCompensation(&state, 2, {kNaN, kNaN});
  EXPECT_TRUE(std::isnan(step.error_m));
  EXPECT_EQ(step.contacts, 0u);
  EXPECT_EQ(state.delta_z_m, before);
  // NaN feet are left out of the step's mean.
  EXPECT_DOUBLE_EQ(AdvanceCompensation(&state, 3, {0.3, kNaN, 0.1}).error_m, 0.2);
}

TEST(ElevationCompensation, TheCorrectionIsClampedAndTheIntegralHeldWhileClamped) {
  CompensationState state;
  state.closed_loop = true;
  for (uint64_t step = 1; step <= 50; ++step) AdvanceCompensation(&state, step, {5.0});
  EXPECT_EQ(state.delta_z_m, kMaxElevationCorrectionM);
  EXPECT_LT(state.integral_error_m, 6.0);  // not 250: no wind-up
}

TEST(ElevationCompensation, StepsMustIncrease) {
  CompensationState state;
  EXPECT_THAT(CheckStepIsNew(state, 1, "step"), IsOk());
  EXPECT_THAT(CheckStepIsNew(state, 0, "step"), StatusIs(absl::StatusCode::kInvalidArgument));
  AdvanceCompensation(&state, 7, {0.0});
  EXPECT_THAT(CheckStepIsNew(state, 7, "step"),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("step: 7")));
  EXPECT_THAT(CheckStepIsNew(state, 8, "step"), IsOk());
}

TEST(ElevationCompensation, ResetForgetsEverythingButTheConfiguration) {
  CompensationState state;
  state.closed_loop = true;
  RunPlant(&state, 5, [](uint64_t) { return 0.1; });
  ConfigureCompensationState(&state, std::nullopt, CompensationGains{0.2, 0.05}, /*reset=*/true);
  EXPECT_TRUE(state.closed_loop);
  EXPECT_EQ(state.gains.proportional, 0.2);
  EXPECT_EQ(state.delta_z_m, 0.0);
  EXPECT_EQ(state.last_step, 0u);
  EXPECT_TRUE(state.history.empty());
}

TEST(ElevationCompensation, GainsOutsideTheirRangeOrUnstableAreRefusedNamingTheField) {
  EXPECT_THAT(ValidateCompensationGains({}), IsOk());
  EXPECT_EQ(ViolatedField(ValidateCompensationGains({kNaN, 0.1})), "gain_proportional");
  EXPECT_EQ(ViolatedField(ValidateCompensationGains({-0.1, 0.1})), "gain_proportional");
  EXPECT_EQ(ViolatedField(ValidateCompensationGains({0.1, 3.0})), "gain_integral");
  EXPECT_EQ(ViolatedField(ValidateCompensationGains({0.6, 0.9})), "gain_integral");
  EXPECT_EQ(ViolatedField(ValidateCompensationGains({0.6, 0.9}, "x.")), "x.gain_integral");
}

TEST(ElevationCompensation, EveryStableGainPairConverges) {
  for (double kp = 0.0; kp <= 1.0; kp += 0.1) {
    for (double ki = 0.05; ki <= 1.0; ki += 0.1) {
      if (!ValidateCompensationGains({kp, ki}).ok()) continue;
      CompensationState state;
      state.closed_loop = true;
      state.gains = {kp, ki};
      const std::vector<double> errors = RunPlant(&state, 400, [](uint64_t) { return 0.1; });
      EXPECT_LT(std::abs(errors.back()), 1e-3) << "k_p " << kp << " k_i " << ki;
    }
  }
}

TEST(MeanElevationOverDisc, AveragesTheKnownCellsWithinTheFoot) {
  GridGeometry grid{.origin_m = {0.0, 0.0}, .resolution_m = 0.05, .rows = 20, .cols = 20};
  ElevationMap map = ElevationMap::AllUnknown(grid, Pose3::Identity());
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = grid.Index(r, c);
      map.label[i] = static_cast<uint8_t>(CellLabel::kKnown);
      // Far cells are high: the disc must leave them out.
      const bool in_foot = (grid.CellCenter(r, c) - Eigen::Vector2d(0.5, 0.5)).norm() <= 0.15;
      map.elevation_m[i] = in_foot ? 1.0f + 0.01f * (c % 2 == 0 ? 1 : -1) : 9.0f;
    }
  }
  EXPECT_NEAR(MeanElevationOverDisc(map, {0.5, 0.5}), 1.0, 0.002);
  EXPECT_TRUE(std::isnan(MeanElevationOverDisc(map, {5.0, 5.0})));
}

TEST(ElevationCorrection, AMapOfTheCorrectedFrameIsRaisedByDeltaZ) {
  const testing::AnalyticPlane plane{.height_m = 0.3, .slope_rad = 0.1, .uphill_azimuth_rad = 0.4};
  auto frame = PreprocessFrame(testing::RenderPlaneFrame(plane, {0.0, 0.0}, 0.2, 1, 96));
  ASSERT_THAT(frame, IsOk());
  const PreprocessedFrame corrected = WithElevationCorrection(*frame, 0.12);
  EXPECT_NEAR(corrected.frame.sensor_in_body.translation().z() -
                  frame->frame.sensor_in_body.translation().z(),
              0.12, 1e-12);
  EXPECT_NEAR(corrected.points_max_world_m.z() - frame->points_max_world_m.z(), 0.12, 1e-12);
  MapSpec spec;
  spec.polygon.vertices_m = {{2.5, -0.5}, {3.5, -0.5}, {3.5, 0.5}, {2.5, 0.5}};
  spec.resolution_m = 0.05;
  const PreprocessedFrame* before[] = {&*frame};
  const PreprocessedFrame* after[] = {&corrected};
  auto plain = LocusSolver().Solve(spec, before);
  auto raised = LocusSolver().Solve(spec, after);
  ASSERT_THAT(plain, IsOk());
  ASSERT_THAT(raised, IsOk());
  int compared = 0;
  for (std::size_t i = 0; i < plain->label.size(); ++i) {
    if (plain->LabelAt(i) != CellLabel::kKnown || raised->LabelAt(i) != CellLabel::kKnown) continue;
    EXPECT_NEAR(raised->elevation_m[i] - plain->elevation_m[i], 0.12, 0.005);
    ++compared;
  }
  EXPECT_GT(compared, 300);
}

}  // namespace
}  // namespace locus::core
