#ifndef LOCUS_SERVER_INTERNAL_WORK_TRACKER_H_
#define LOCUS_SERVER_INTERNAL_WORK_TRACKER_H_

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace locus::server::internal {

// Counts the work the service has accepted and not yet delivered (a map
// request until its call is done, a stream while frames are in flight), so
// that shutdown can let that work finish and then stop at once instead of
// waiting out its grace period for idle connections. Thread-safe.
class WorkTracker {
 public:
  // Counts one unit of work; false (nothing counted) once draining.
  bool TryBegin();
  // Ends a unit counted by TryBegin.
  void End();
  // From now on TryBegin refuses.
  void StartDraining();
  bool draining() const;
  // Blocks until no unit is counted or `timeout` has passed; true when idle.
  bool AwaitIdle(absl::Duration timeout);
  int active() const;

 private:
  mutable absl::Mutex mutex_;
  int active_ ABSL_GUARDED_BY(mutex_) = 0;
  bool draining_ ABSL_GUARDED_BY(mutex_) = false;
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_WORK_TRACKER_H_
