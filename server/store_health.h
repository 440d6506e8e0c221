#ifndef LOCUS_SERVER_STORE_HEALTH_H_
#define LOCUS_SERVER_STORE_HEALTH_H_

#include <functional>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace locus::server {

// Watches whether the frame store can write, so that health reflects it: a
// thread of its own calls `check` (ImageQueue::CheckStoreWritable, which
// also resumes a store whose disk has space again) every `interval` and
// calls `on_change` with its answer whenever writability flips (the store
// starts out writable). Polling, not waiting for the next frame, is what
// brings health back promptly when no frame is arriving.
//
// `on_change` runs on the watcher's thread, never after Stop() returns.
class StoreHealthWatcher {
 public:
  using Check = std::function<absl::Status()>;
  using OnChange = std::function<void(const absl::Status& writable)>;

  StoreHealthWatcher(Check check, OnChange on_change, absl::Duration interval);
  ~StoreHealthWatcher() { Stop(); }
  StoreHealthWatcher(const StoreHealthWatcher&) = delete;
  StoreHealthWatcher& operator=(const StoreHealthWatcher&) = delete;

  // Ends the watch and joins the thread. Idempotent.
  void Stop();

 private:
  void Run();

  const Check check_;
  const OnChange on_change_;
  const absl::Duration interval_;
  absl::Mutex mutex_;
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  std::thread thread_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_STORE_HEALTH_H_
