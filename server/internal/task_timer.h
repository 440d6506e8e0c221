#ifndef LOCUS_SERVER_INTERNAL_TASK_TIMER_H_
#define LOCUS_SERVER_INTERNAL_TASK_TIMER_H_

#include <cstdint>
#include <functional>
#include <map>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace locus::server::internal {

// One thread that runs short tasks at given times: a watch's next map once
// its minimum interval has passed, a retry when the map pool was full. Tasks
// run one after another on that thread, so they must be quick (take a lock,
// submit work elsewhere). Thread-safe.
class TaskTimer {
 public:
  using TaskId = uint64_t;

  TaskTimer();
  // Stops the thread; tasks not yet started are dropped.
  ~TaskTimer();
  TaskTimer(const TaskTimer&) = delete;
  TaskTimer& operator=(const TaskTimer&) = delete;

  // Runs `task` at `when` (at once when `when` has passed).
  TaskId RunAt(absl::Time when, std::function<void()> task);
  // True when the task was removed before it started: it will never run.
  // False when it has started (it may still be running) or is unknown.
  bool Cancel(TaskId id);
  int pending() const;

 private:
  struct Task {
    absl::Time when;
    std::function<void()> run;
  };

  void Loop();

  mutable absl::Mutex mutex_;
  TaskId next_id_ ABSL_GUARDED_BY(mutex_) = 1;
  // Few entries (one per open watch at most): the earliest is found by a scan.
  std::map<TaskId, Task> tasks_ ABSL_GUARDED_BY(mutex_);
  uint64_t changes_ ABSL_GUARDED_BY(mutex_) = 0;  // wakes the loop when tasks_ changes
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  std::thread thread_;
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_TASK_TIMER_H_
