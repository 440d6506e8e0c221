#include "server/worker_pool.h"

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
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

// The calling thread's nice value and name.
int ThisThreadsNice() { return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); }
std::string ThisThreadsName() {
  char name[16] = {};
  pthread_getname_np(pthread_self(), name, sizeof(name));
  return name;
}

TEST(WorkerPoolTest, ThreadsAreNamedAfterThePoolAndRunAtItsNice) {
  const int process_nice = ThisThreadsNice();
  absl::Mutex mutex;
  std::set<std::string> names;
  std::set<int> nices;
  {
    WorkerPool pool("map", 2, 10, /*nice=*/7);
    EXPECT_EQ(pool.nice(), 7);
    absl::Notification release;
    std::atomic<int> started = 0;
    // Two tasks at once: one on each thread.
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(pool.TrySubmit([&] {
        {
          absl::MutexLock lock(&mutex);
          names.insert(ThisThreadsName());
          nices.insert(ThisThreadsNice());
        }
        ++started;
        release.WaitForNotification();
      }));
    }
    WaitUntil([&] { return started.load() == 2; });
    release.Notify();
  }
  EXPECT_EQ(names, (std::set<std::string>{"locus-map-0", "locus-map-1"}));
  EXPECT_EQ(nices, (std::set<int>{std::min(process_nice + 7, kMaxWorkerNice)}));
  EXPECT_EQ(ThisThreadsNice(), process_nice);  // the caller's own priority is untouched
}

TEST(WorkerPoolTest, ANiceOfZeroKeepsTheProcesssPriority) {
  const int process_nice = ThisThreadsNice();
  std::atomic<int> nice = -100;
  {
    WorkerPool pool("ingest", 1, 10);
    EXPECT_EQ(pool.nice(), 0);
    ASSERT_TRUE(pool.TrySubmit([&] { nice = ThisThreadsNice(); }));
  }
  EXPECT_EQ(nice, process_nice);
}

}  // namespace
}  // namespace locus::server
