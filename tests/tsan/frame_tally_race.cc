// locus_tsan_frame_tally [--racy]: the proof that the ThreadSanitizer job
// can see a race in Locus code (tests/tsan/README.md). Two tasks on a
// locus::server::WorkerPool count a stored frame each into a FrameTally, in
// the style of ImageQueue's counters: guarded by an absl::Mutex, the main
// thread waiting for both with an absl::Notification. With --racy, the count
// is also bumped outside the lock: a data race TSan must report (the ctest
// locus_tsan_reports_deliberate_race). Without it the program is race-free
// and TSan must stay silent (locus_tsan_silent_on_race_free_twin), which it
// does only if the Abseil synchronisation is visible to it.
//
// The two tasks take turns to count (taking_turns.h), so their counts are
// never ordered by the pool's own locking and the race is reported on
// every run.

#include <atomic>
#include <cstdio>
#include <string_view>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "server/worker_pool.h"
#include "tests/tsan/taking_turns.h"

namespace {

constexpr int kTasks = 2;

class FrameTally {
 public:
  explicit FrameTally(bool racy) : racy_(racy) {}

  void CountStored() {
    if (racy_) ++frames_stored_unguarded_;  // the deliberate race
    absl::MutexLock lock(&mutex_);
    ++frames_stored_;
  }

  int frames_stored() const {
    absl::MutexLock lock(&mutex_);
    return frames_stored_;
  }

 private:
  const bool racy_;
  mutable absl::Mutex mutex_;
  int frames_stored_ ABSL_GUARDED_BY(mutex_) = 0;
  // In an 8-byte word of its own: TSan keeps 4 shadow cells per word, and
  // the guarded count's accesses in the same word could evict the first
  // task's write before the second's, hiding the race in an odd run.
  alignas(64) int frames_stored_unguarded_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const bool racy = argc > 1 && std::string_view(argv[1]) == "--racy";
  FrameTally tally(racy);
  locus::tsan::TakingTurns turns;
  std::atomic<int> finished{0};
  // Written by the last task before it notifies, read by main after the
  // wait: ordered by the Notification alone.
  int last_task_seen = 0;
  absl::Notification all_counted;

  locus::server::WorkerPool pool("tally", kTasks, kTasks);
  for (int i = 0; i < kTasks; ++i) {
    const bool submitted = pool.TrySubmit([&] {
      turns.Take([&] { tally.CountStored(); });
      if (finished.fetch_add(1, std::memory_order_relaxed) + 1 == kTasks) {
        last_task_seen = tally.frames_stored();
        all_counted.Notify();
      }
    });
    if (!submitted) {
      std::fprintf(stderr, "the pool refused a task\n");
      return 1;
    }
  }
  all_counted.WaitForNotification();
  std::printf("frames stored: %d (last task saw %d)\n", tally.frames_stored(), last_task_seen);
  return tally.frames_stored() == kTasks ? 0 : 1;
}
