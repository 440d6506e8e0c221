// internal::TaskTimer, the watches' wake-up clock: order, cancellation,
// and dropping what is left at destruction.

#include "server/internal/task_timer.h"

#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::server::internal {
namespace {

using ::testing::ElementsAre;

TEST(TaskTimerTest, TasksRunInTheOrderOfTheirTimesNotBefore) {
  TaskTimer timer;
  absl::Mutex mutex;
  std::vector<std::string> ran;
  absl::Notification last;
  const absl::Time now = absl::Now();
  std::vector<absl::Duration> lateness;
  const auto record = [&](std::string name, absl::Time when) {
    return [&, name, when] {
      absl::MutexLock lock(&mutex);
      ran.push_back(name);
      lateness.push_back(absl::Now() - when);
    };
  };
  timer.RunAt(now + absl::Milliseconds(60), [&, when = now + absl::Milliseconds(60)] {
    record("c", when)();
    last.Notify();
  });
  timer.RunAt(now + absl::Milliseconds(20), record("a", now + absl::Milliseconds(20)));
  timer.RunAt(now + absl::Milliseconds(40), record("b", now + absl::Milliseconds(40)));
  ASSERT_TRUE(last.WaitForNotificationWithTimeout(absl::Seconds(20)));
  absl::MutexLock lock(&mutex);
  EXPECT_THAT(ran, ElementsAre("a", "b", "c"));
  for (absl::Duration late : lateness) EXPECT_GE(late, absl::ZeroDuration());
}

TEST(TaskTimerTest, ACancelledTaskNeverRuns) {
  TaskTimer timer;
  bool cancelled_ran = false;
  absl::Notification after;
  const absl::Time now = absl::Now();
  const TaskTimer::TaskId id =
      timer.RunAt(now + absl::Milliseconds(10), [&] { cancelled_ran = true; });
  EXPECT_TRUE(timer.Cancel(id));
  EXPECT_FALSE(timer.Cancel(id));  // already gone
  timer.RunAt(now + absl::Milliseconds(30), [&] { after.Notify(); });
  ASSERT_TRUE(after.WaitForNotificationWithTimeout(absl::Seconds(20)));
  EXPECT_FALSE(cancelled_ran);
}

TEST(TaskTimerTest, CancelOfAStartedTaskSaysSo) {
  TaskTimer timer;
  absl::Notification started;
  absl::Notification release;
  const TaskTimer::TaskId id = timer.RunAt(absl::Now(), [&] {
    started.Notify();
    release.WaitForNotification();
  });
  ASSERT_TRUE(started.WaitForNotificationWithTimeout(absl::Seconds(20)));
  EXPECT_FALSE(timer.Cancel(id));
  release.Notify();
}

TEST(TaskTimerTest, DestructionDropsTasksNotYetDue) {
  auto ran = std::make_shared<bool>(false);
  {
    TaskTimer timer;
    timer.RunAt(absl::Now() + absl::Hours(1), [ran] { *ran = true; });
    EXPECT_EQ(timer.pending(), 1);
  }  // returns at once
  EXPECT_FALSE(*ran);
}

}  // namespace
}  // namespace locus::server::internal
