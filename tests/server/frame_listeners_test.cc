// The Image Queue Manager's frame listeners (the hook WatchElevationMap
// subscribes with): who is told of a stored frame, when, and after what.

#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"
#include "tests/server/image_queue_reads.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::ElementsAre;
using testing::LoadedFrames;
using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

std::unique_ptr<ImageQueue> MemoryQueue() {
  absl::StatusOr<std::unique_ptr<ImageQueue>> queue =
      ImageQueue::Create(storage::OpenFrameStore("memory").value());
  EXPECT_THAT(queue, IsOk());
  return *std::move(queue);
}

core::RangeFrame Frame(uint64_t frame_id) {
  return MakePlaneFrame(PlaneFrameOptions{.frame_id = frame_id,
                                          .acquired_ns = static_cast<int64_t>(frame_id) * 1000});
}

TEST(FrameListenersTest, ListenerHearsEachNewlyStoredFrameOnceTheQueueHoldsIt) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  std::vector<uint64_t> heard;
  std::vector<std::size_t> snapshot_sizes;
  FrameListenerRegistry::Handle handle =
      queue->AddFrameListener([&](const core::PreprocessedFrame& frame) {
        heard.push_back(frame.frame.frame_id);
        snapshot_sizes.push_back(LoadedFrames(*queue, "", 0).size());
      });

  ASSERT_THAT(queue->Ingest(Frame(1)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame(2)), IsOk());

  EXPECT_THAT(heard, ElementsAre(1, 2));
  EXPECT_THAT(snapshot_sizes, ElementsAre(1, 2));  // visible before the listener runs
}

TEST(FrameListenersTest, DuplicatesAndRefusedFramesAreNotHeard) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  std::vector<uint64_t> heard;
  FrameListenerRegistry::Handle handle = queue->AddFrameListener(
      [&](const core::PreprocessedFrame& frame) { heard.push_back(frame.frame.frame_id); });

  ASSERT_THAT(queue->Ingest(Frame(1)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame(1)), IsOk());  // duplicate
  core::RangeFrame bad = Frame(2);
  bad.range_counts.pop_back();
  EXPECT_FALSE(queue->Ingest(std::move(bad)).ok());

  EXPECT_THAT(heard, ElementsAre(1));
}

TEST(FrameListenersTest, ResetHandleIsNeverCalledAgain) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  int calls_a = 0;
  int calls_b = 0;
  FrameListenerRegistry::Handle a =
      queue->AddFrameListener([&](const core::PreprocessedFrame&) { ++calls_a; });
  {
    FrameListenerRegistry::Handle b =
        queue->AddFrameListener([&](const core::PreprocessedFrame&) { ++calls_b; });
    ASSERT_THAT(queue->Ingest(Frame(1)), IsOk());
  }
  a.Reset();
  ASSERT_THAT(queue->Ingest(Frame(2)), IsOk());

  EXPECT_EQ(calls_a, 1);
  EXPECT_EQ(calls_b, 1);
  EXPECT_FALSE(a.registered());
}

TEST(FrameListenersTest, MovedHandleKeepsTheListenerRegistered) {
  FrameListenerRegistry registry;
  int calls = 0;
  FrameListenerRegistry::Handle moved;
  {
    FrameListenerRegistry::Handle original =
        registry.Add([&](const core::PreprocessedFrame&) { ++calls; });
    moved = std::move(original);
  }
  EXPECT_EQ(registry.size(), 1);
  registry.Notify(core::PreprocessedFrame());
  EXPECT_EQ(calls, 1);
  moved.Reset();
  EXPECT_EQ(registry.size(), 0);
}

TEST(FrameListenersTest, ResetWaitsForACallInProgress) {
  FrameListenerRegistry registry;
  absl::Notification in_call;
  absl::Notification release;
  absl::Mutex mutex;
  std::vector<std::string> events;
  FrameListenerRegistry::Handle handle = registry.Add([&](const core::PreprocessedFrame&) {
    in_call.Notify();
    release.WaitForNotification();
    absl::MutexLock lock(&mutex);
    events.push_back("listener returned");
  });
  std::thread notifier([&] { registry.Notify(core::PreprocessedFrame()); });
  in_call.WaitForNotification();
  std::thread resetter([&] {
    handle.Reset();
    absl::MutexLock lock(&mutex);
    events.push_back("reset returned");
  });
  release.Notify();
  notifier.join();
  resetter.join();
  // Whatever the scheduling, Reset cannot return while the listener runs.
  EXPECT_THAT(events, ElementsAre("listener returned", "reset returned"));
  registry.Notify(core::PreprocessedFrame());
  EXPECT_THAT(events, ::testing::SizeIs(2));
}

}  // namespace
}  // namespace locus::server
