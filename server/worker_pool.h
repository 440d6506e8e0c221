#ifndef LOCUS_SERVER_WORKER_POOL_H_
#define LOCUS_SERVER_WORKER_POOL_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace locus::server {

// Threads for a pool asked for `requested` threads: `requested` when > 0,
// otherwise the machine's hardware threads, and never fewer than 2.
int ResolveWorkerThreads(int requested);

// The most a pool's threads may lower their priority, and the lowest
// priority there is (Linux nice 19).
inline constexpr int kMaxWorkerNice = 19;

// A fixed set of threads fed by a bounded FIFO queue. Map computation and
// disk I/O run here, never on gRPC callback threads. When the queue is full
// TrySubmit refuses the task, so the caller can push back on its client
// (RESOURCE_EXHAUSTED) instead of letting the queue grow. Thread-safe.
//
// Each thread is named "locus-<name>-<i>" (as `top -H` and /proc show it) and,
// with `nice` > 0, lowers its own scheduling priority by that much (to at
// most nice 19) before
// its first task (Linux nice is per thread: setpriority on its thread id).
// That is how ingest keeps its share of the cores under any map load: the
// map pool runs niced, so a runnable ingest thread gets the CPU first
// (server/README.md, "Sharing the cores"). Raising nice needs no privilege;
// a thread cannot lower it again, and threads it starts inherit it: a
// library's thread pool first started from a niced task runs niced.
class WorkerPool {
 public:
  // Starts `threads` threads (>= 1) with room for `queue_capacity` (>= 1)
  // tasks waiting to start; tasks already running do not count. `nice` is
  // clamped to [0, kMaxWorkerNice].
  WorkerPool(std::string name, int threads, int queue_capacity, int nice = 0);
  // Shutdown(), then joins.
  ~WorkerPool();

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task`; false when the queue is full or the pool is shut down
  // (the task is then dropped, not run).
  bool TrySubmit(std::function<void()> task);

  // Refuses new tasks, runs every task already queued, and joins the
  // threads. Idempotent; must not be called from one of the pool's tasks.
  void Shutdown();

  const std::string& name() const { return name_; }
  int threads() const { return static_cast<int>(threads_.size()); }
  int queue_capacity() const { return queue_capacity_; }
  // How much lower than the process the threads run (0: as the process).
  int nice() const { return nice_; }
  // Tasks waiting to start.
  int queued() const;
  // Tasks running now.
  int running() const;
  // Tasks TrySubmit refused since the start (queue full or shut down).
  uint64_t refused() const {
    absl::MutexLock lock(&mutex_);
    return refused_;
  }

 private:
  void Run(int index);
  bool ReadyLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const std::string name_;
  const int queue_capacity_;
  const int nice_;
  mutable absl::Mutex mutex_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mutex_);
  int running_ ABSL_GUARDED_BY(mutex_) = 0;
  uint64_t refused_ ABSL_GUARDED_BY(mutex_) = 0;
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  absl::Mutex join_mutex_;  // serialises Shutdown()
  std::vector<std::thread> threads_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_WORKER_POOL_H_
