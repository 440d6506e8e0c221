#include "sensor_bridge/bridge/sim_frame_source.h"

#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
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

TEST(SimFrameSource, RefusesBadOptionsNamingTheFlag) {
  SimSourceOptions options;
  options.steps = -1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--steps")));
  options.steps = 1;
  options.noise_sigma_m = -0.1;
  EXPECT_THAT(SimFrameSource::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--noise-m")));
}

TEST(SimFrameSource, DefaultSourceIdNamesScenarioAndSeed) {
  EXPECT_EQ(DefaultSimSourceId(sim::Scenario::kObstacleCourse, 11), "sim-obstacle-course-s11");
}

}  // namespace
}  // namespace locus::bridge
