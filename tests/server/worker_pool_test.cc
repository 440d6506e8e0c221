#include "server/worker_pool.h"

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"

namespace locus::server {
namespace {

void WaitUntil(const std::function<bool()>& condition) {
  while (!condition()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

TEST(ResolveWorkerThreadsTest, ZeroMeansOnePerCoreAndNeverFewerThanTwo) {
  EXPECT_GE(ResolveWorkerThreads(0), 2);
  EXPECT_GE(ResolveWorkerThreads(0), static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(ResolveWorkerThreads(1), 1);
  EXPECT_EQ(ResolveWorkerThreads(7), 7);
}

TEST(WorkerPoolTest, RunsEverySubmittedTask) {
  std::atomic<int> ran = 0;
  {
    WorkerPool pool("test", 3, 100);
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(pool.TrySubmit([&] { ++ran; }));
  }
  EXPECT_EQ(ran, 100);
}

TEST(WorkerPoolTest, RefusesATaskWhenTheQueueIsFull) {
  WorkerPool pool("test", 1, 2);
  absl::Notification started;
  absl::Notification release;
  ASSERT_TRUE(pool.TrySubmit([&] {
    started.Notify();
    release.WaitForNotification();
  }));
  started.WaitForNotification();  // running tasks do not take queue room
  EXPECT_TRUE(pool.TrySubmit([] {}));
  EXPECT_TRUE(pool.TrySubmit([] {}));
  EXPECT_EQ(pool.queued(), 2);
  EXPECT_EQ(pool.running(), 1);
  bool refused_ran = false;
  EXPECT_FALSE(pool.TrySubmit([&] { refused_ran = true; }));
  release.Notify();
  WaitUntil([&] { return pool.queued() == 0 && pool.running() == 0; });
  EXPECT_TRUE(pool.TrySubmit([] {}));  // room again
  pool.Shutdown();
  EXPECT_FALSE(refused_ran);
}

TEST(WorkerPoolTest, ShutdownRunsQueuedTasksThenRefusesNewOnes) {
  WorkerPool pool("test", 1, 10);
  absl::Notification release;
  std::atomic<int> ran = 0;
  ASSERT_TRUE(pool.TrySubmit([&] { release.WaitForNotification(); }));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pool.TrySubmit([&] { ++ran; }));
  std::thread stopper([&] { pool.Shutdown(); });
  WaitUntil([&] { return !pool.TrySubmit([] {}); });  // refused once stopping
  release.Notify();
  stopper.join();
  EXPECT_EQ(ran, 5);
  pool.Shutdown();  // idempotent
}

TEST(WorkerPoolTest, RunsTasksInParallel) {
  WorkerPool pool("test", 2, 4);
  absl::Notification both_running;
  std::atomic<int> running = 0;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(pool.TrySubmit([&] {
      if (++running == 2) both_running.Notify();
      both_running.WaitForNotification();
    }));
  }
  EXPECT_TRUE(both_running.WaitForNotificationWithTimeout(absl::Seconds(30)));
}

}  // namespace
}  // namespace locus::server
