#ifndef LOCUS_SERVER_MAP_ADMISSION_H_
#define LOCUS_SERVER_MAP_ADMISSION_H_

#include <cstdint>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace locus::server {

// Admission of map computations by the work they would queue, not by their
// count: a count treats a 1,600-cell foothold map like a 160,000-cell site
// map of 100 frames, so a few site maps would shut out cheap maps, and a
// burst of cheap ones would be refused though the workers clear it in
// milliseconds. Each map weighs work units (MapWorkUnits: cells x frames
// examined, plus a fixed part), and is admitted while the estimated wait of
// the work queued ahead of it, at the rate maps have lately been built,
// stays within max_queue_delay. A refusal is RESOURCE_EXHAUSTED carrying
// that estimated wait as the time to come back (proto::WithRetryDelay).
// Thread-safe.
class MapAdmission {
 public:
  // `threads`: the map workers the queue drains through (>= 1).
  MapAdmission(int threads, absl::Duration max_queue_delay);

  // RESOURCE_EXHAUSTED when the queued work alone already waits longer than
  // max_queue_delay: asked before a request is parsed, so a refusal under
  // overload costs next to nothing.
  absl::Status CheckOpen(absl::string_view method);
  // Queues `units` of work, or refuses RESOURCE_EXHAUSTED when the wait
  // including them would exceed max_queue_delay. An empty queue admits any
  // map (the size limits of a request are checked before, as
  // INVALID_ARGUMENT).
  absl::Status Admit(absl::string_view method, uint64_t units);
  // An admitted map leaves the queue: it starts, or is dropped.
  void Leave(uint64_t units);
  // An admitted map took `elapsed` on its worker: the rate learns from it.
  void Record(uint64_t units, absl::Duration elapsed);

  // The wait the work queued now would cause a new map.
  absl::Duration EstimatedWait() const;
  uint64_t queued_units() const;
  absl::Duration max_queue_delay() const { return max_queue_delay_; }
  // Maps refused by CheckOpen or Admit since the start.
  uint64_t refused() const;

 private:
  absl::Duration WaitLocked(uint64_t units) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // Counts the refusal and says when to come back.
  absl::Status Refusal(absl::string_view method, absl::Duration wait);

  const int threads_;
  const absl::Duration max_queue_delay_;
  mutable absl::Mutex mutex_;
  uint64_t queued_units_ ABSL_GUARDED_BY(mutex_) = 0;
  double seconds_per_unit_ ABSL_GUARDED_BY(mutex_);
  uint64_t refused_ ABSL_GUARDED_BY(mutex_) = 0;
};

// The work units of a map of `cells` cells examining `frames` frames.
uint64_t MapWorkUnits(int64_t cells, int64_t frames);

}  // namespace locus::server

#endif  // LOCUS_SERVER_MAP_ADMISSION_H_
