#include "sensor_bridge/bridge/sim_frame_source.h"

#include <limits>

#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(SimFrameSource, ProducesTheRequestedStepsOfValidFramesThenEnds) {
  SimSourceOptions options;
  options.scenario = sim::Scenario::kField;
  options.steps = 2;
  options.seed = 3;
  auto source = SimFrameSource::Create(options);
  ASSERT_THAT(source, IsOk());
  for (uint64_t id = 1; id <= 2; ++id) {
    auto frame = (*source)->Next();
    ASSERT_THAT(frame, IsOk());
    ASSERT_TRUE(frame->has_value());
    EXPECT_EQ((*frame)->frame_id, id);
    EXPECT_EQ((*frame)->source_id, "sim-field-s3");
    EXPECT_THAT(core::ValidateRangeFrame(**frame), IsOk());
  }
  auto end = (*source)->Next();
  ASSERT_THAT(end, IsOk());
  EXPECT_FALSE(end->has_value());
}

TEST(SimFrameSource, SourceIdFlagReplacesTheDefault) {
  SimSourceOptions options;
  options.scenario = sim::Scenario::kField;
  options.steps = 1;
  options.source_id = "ambler";
  auto source = SimFrameSource::Create(options);
  ASSERT_THAT(source, IsOk());
  auto frame = (*source)->Next();
  ASSERT_THAT(frame, IsOk());
  ASSERT_TRUE(frame->has_value());
  EXPECT_EQ((*frame)->source_id, "ambler");
}

TEST(SimFrameSource, AStartTimeMovesEveryFrameAndKeepsTheWalksPeriod) {
  SimSourceOptions options;
  options.scenario = sim::Scenario::kField;
  options.steps = 3;
  auto fixed = SimFrameSource::Create(options);
  options.start_time_ns = 1'766'620'800'000'000'000;  // 2025-12-25T00:00:00Z
  auto later = SimFrameSource::Create(options);
  ASSERT_THAT(fixed, IsOk());
  ASSERT_THAT(later, IsOk());
  for (int64_t n = 0; n < options.steps; ++n) {
    auto a = (*fixed)->Next();
    auto b = (*later)->Next();
    ASSERT_THAT(a, IsOk());
    ASSERT_THAT(b, IsOk());
    ASSERT_TRUE(a->has_value() && b->has_value());
    EXPECT_EQ((*a)->acquired_ns, sim::kDefaultWalkEpochNs + n * 2'000'000'000);
    EXPECT_EQ((*b)->acquired_ns, options.start_time_ns + n * 2'000'000'000);
    // Only the time differs.
    EXPECT_EQ((*a)->range_counts, (*b)->range_counts);
    EXPECT_EQ((*a)->robot.body_in_world.matrix(), (*b)->robot.body_in_world.matrix());
  }
}

TEST(SimFrameSource, AStepPeriodSpacesTheFramesTimesAndNothingElse) {
  SimSourceOptions options;
  options.scenario = sim::Scenario::kField;
  options.steps = 3;
  options.start_time_ns = 1'766'620'800'000'000'000;
  auto walk_period = SimFrameSource::Create(options);
  options.step_period_ns = 125'000'000;  // a replay at 8 Hz
  auto replay_period = SimFrameSource::Create(options);
  ASSERT_THAT(walk_period, IsOk());
  ASSERT_THAT(replay_period, IsOk());
  ASSERT_THAT((*replay_period)->SkipFrames(1), IsOk());
  ASSERT_THAT((*walk_period)->SkipFrames(1), IsOk());
  for (int64_t n = 1; n < options.steps; ++n) {
    auto a = (*walk_period)->Next();
    auto b = (*replay_period)->Next();
    ASSERT_THAT(a, IsOk());
    ASSERT_THAT(b, IsOk());
    ASSERT_TRUE(a->has_value() && b->has_value());
    EXPECT_EQ((*a)->acquired_ns, options.start_time_ns + n * 2'000'000'000);
    EXPECT_EQ((*b)->acquired_ns, options.start_time_ns + n * 125'000'000);
    EXPECT_EQ((*a)->range_counts, (*b)->range_counts);
    EXPECT_EQ((*a)->robot.body_in_world.matrix(), (*b)->robot.body_in_world.matrix());
  }
}

TEST(SimFrameSource, RefusesBadOptionsNamingTheFlag) {
  SimSourceOptions options;
  options.steps = -1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--steps")));
  options.steps = 1;
  options.noise_sigma_m = -0.1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--noise-m")));
  options.noise_sigma_m = 0.0;
  options.start_time_ns = -1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--start_time_ns")));
  options.start_time_ns = std::numeric_limits<int64_t>::max() - 1'000'000'000;
  options.steps = 2;  // the second frame's time would wrap
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("past INT64_MAX")));
  options.start_time_ns = 0;
  options.step_period_ns = -1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--step_period_s")));
  options.step_period_ns = kMaxSimStepPeriodNs + 1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--step_period_s")));
}

TEST(SimFrameSource, DefaultSourceIdNamesScenarioAndSeed) {
  EXPECT_EQ(DefaultSimSourceId(sim::Scenario::kObstacleCourse, 11), "sim-obstacle-course-s11");
}

}  // namespace
}  // namespace locus::bridge
