#include "server/internal/work_tracker.h"

#include <thread>

#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace locus::server::internal {
namespace {

TEST(WorkTrackerTest, CountsUnitsUntilEnded) {
  WorkTracker work;
  EXPECT_TRUE(work.AwaitIdle(absl::ZeroDuration()));
  ASSERT_TRUE(work.TryBegin());
  ASSERT_TRUE(work.TryBegin());
  EXPECT_EQ(work.active(), 2);
  EXPECT_FALSE(work.AwaitIdle(absl::Milliseconds(10)));
  work.End();
  work.End();
  EXPECT_TRUE(work.AwaitIdle(absl::ZeroDuration()));
}

TEST(WorkTrackerTest, DrainingRefusesNewUnitsAndAwaitsTheOthers) {
  WorkTracker work;
  ASSERT_TRUE(work.TryBegin());
  work.StartDraining();
  EXPECT_TRUE(work.draining());
  EXPECT_FALSE(work.TryBegin());
  std::thread ender([&] {
    absl::SleepFor(absl::Milliseconds(20));
    work.End();
  });
  EXPECT_TRUE(work.AwaitIdle(absl::Seconds(30)));
  ender.join();
  EXPECT_EQ(work.active(), 0);
}

}  // namespace
}  // namespace locus::server::internal
