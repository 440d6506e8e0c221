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

// Frames `first` to steps - 1 of both sources are the same walk, only their
// times differ: frame n of `a` at a_ns + n * a_period_ns, of `b` at b_ns +
// n * b_period_ns.
void ExpectTheSameWalkAtOtherTimes(SimFrameSource& a, int64_t a_ns, int64_t a_period_ns,
                                   SimFrameSource& b, int64_t b_ns, int64_t b_period_ns,
                                   int64_t first, int64_t steps) {
  for (int64_t n = first; n < steps; ++n) {
    auto from_a = a.Next();
    auto from_b = b.Next();
    ASSERT_THAT(from_a, IsOk());
    ASSERT_THAT(from_b, IsOk());
    ASSERT_TRUE(from_a->has_value() && from_b->has_value());
    EXPECT_EQ((*from_a)->acquired_ns, a_ns + n * a_period_ns);
    EXPECT_EQ((*from_b)->acquired_ns, b_ns + n * b_period_ns);
    EXPECT_EQ((*from_a)->range_counts, (*from_b)->range_counts);
    EXPECT_EQ((*from_a)->robot.body_in_world.matrix(), (*from_b)->robot.body_in_world.matrix());
  }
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
  ExpectTheSameWalkAtOtherTimes(**fixed, sim::kDefaultWalkEpochNs, 2'000'000'000, **later,
                                options.start_time_ns, 2'000'000'000, 0, options.steps);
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
  // Skipped frames keep their place in time too.
  ASSERT_THAT((*walk_period)->SkipFrames(1), IsOk());
  ASSERT_THAT((*replay_period)->SkipFrames(1), IsOk());
  ExpectTheSameWalkAtOtherTimes(**walk_period, options.start_time_ns, 2'000'000'000,
                                **replay_period, options.start_time_ns, 125'000'000, 1,
                                options.steps);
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
  options.step_period_ns = 0;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--step_period_s")));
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
